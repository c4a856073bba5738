"""The dashboard's exports as strings (the Files panel's buttons wrap them: views/exportbuttons.py).

A mixin of :class:`~railnoise_app.dashboard.Dashboard` (kept out of the shell module so it stays
short); the methods read the dashboard's views and configuration.
"""
from __future__ import annotations

from . import exports

__all__ = ["DashboardExports"]


class DashboardExports:
    """``export_*`` methods of the dashboard: the current results as CSV/JSON text."""

    def export_config_json(self) -> str:
        """The configuration as JSON (the ``railnoise config`` shape)."""
        return exports.dumps(self.config())

    def export_receptance_csv(self) -> str:
        """The receptance map (positions in the bay × frequencies) as long-format CSV."""
        return self.receptance_view.result["map"].to_csv()

    def export_receptance_json(self) -> str:
        """Receptance map, Fig. 1 curves and decay rates as JSON, with the configuration."""
        res = self.receptance_view.result
        fig1 = {**res["fig1"].to_dict(), "labels": list(self.receptance_view.fig1_positions())}
        return exports.dumps({"configuration": self.config(), "map": res["map"].to_dict(),
                              "fig1": fig1, "units": res["map"].units})

    def export_interaction_csv(self) -> str:
        """Time histories (full resolution) of the current interaction run as CSV."""
        return self.interaction_view.result.to_csv()

    def export_band_levels_csv(self) -> str:
        """One-third-octave contact-force band levels (dB re 1 N) as CSV; empty = no level."""
        return self.interaction_view.result.band_levels_csv()

    def export_interaction_json(self) -> str:
        """The interaction run (time histories, spectrum, band levels, warnings) as JSON."""
        return exports.dumps({**self.interaction_view.result.to_dict(),
                              "configuration": self.config()})

    def export_noise_json(self) -> str:
        """Sound power by component, equivalent roughness and dB(A) totals as JSON."""
        units = {"sound_power": "dB re 1 pW", "totals": "dB(A) re 1 pW",
                 "roughness": "dB re 1 µm", "frequency": "Hz"}
        return exports.dumps({**self.noise_view.to_dict(), "totals_dba": self.noise_view.totals(),
                              "units": units, "configuration": self.config()})

    def export_passby_json(self) -> str:
        """The pass-by (L_AF(t), ISO 3095 levels, receiver spectrum) as JSON."""
        return exports.dumps({**self.passby_view.result.to_dict(), "configuration": self.config()})

    def export_study_json(self) -> str:
        """The last speed study (dB(A) vs speed for the three cases) as JSON."""
        data = self.study_view.to_dict()
        if data is None:
            raise ValueError("no speed study yet: press 'Run speed study' on the Speed study page")
        return exports.dumps({**data, "stale": self.study_view.stale, "configuration": self.config()})
