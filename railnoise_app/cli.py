"""``railnoise`` command line: config, receptance, simulate, noise, passby, sweep, serve,
auralise, wheel-modes.

Machine output (``--format json``) is a public contract: keys are only ever added.
Errors are one ``railnoise: error: ...`` line on stderr (exit status 2); warnings (inputs inside
the bounds that the model cannot vouch for) are ``railnoise: warning: ...`` lines on stderr and
the ``warnings`` list of the JSON output.
"""
from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from .config import default_config, load_config_file, parse_set
from .models.base import ConfigError
from .models.scenario import Scenario
from .physics.bands import band_label

__all__ = ["main", "build_parser"]


class CLIError(Exception):
    """A user error: printed as one line, exit status 2."""


def _add_common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--config", metavar="FILE.json", help="configuration file (any subset of keys)")
    p.add_argument("--set", action="append", default=[], metavar="OBJECT.NAME=VALUE",
                   help="override one parameter, e.g. support.pad_stiffness=120e6 (repeatable)")
    p.add_argument("--format", choices=("table", "json"), default="table",
                   help="output format (default: a readable table)")


def _scenario(args) -> Scenario:
    """The scenario of a command: defaults, then ``--config``, then ``--set``.

    All or nothing: each fragment is validated as a whole before it is applied, and the
    scenario is only returned when every fragment applied.
    """
    scenario = Scenario()
    if args.config:
        scenario.apply_config(load_config_file(args.config))
    if args.set:
        scenario.apply_config(parse_set(args.set, scenario.objects()))
    return scenario


def cmd_config(args) -> int:
    if args.config or args.set:
        cfg = _scenario(args).to_config()
    else:
        cfg = default_config()
    print(json.dumps(cfg, indent=2))
    return 0


#: ``railnoise receptance`` limits: frequency range in Hz (the Timoshenko rail on discrete
#: supports; the dashboard shows 20 Hz – 5 kHz), frequencies, positions and their product
#: (1e6 points: about 2 s and 300 MB).
RECEPTANCE_F_RANGE_HZ = (1.0, 20000.0)
MAX_RECEPTANCE_FREQUENCIES = 20000
MAX_RECEPTANCE_POSITIONS = 1000
MAX_RECEPTANCE_POINTS = 1_000_000
#: Rows of the ``railnoise receptance`` table (more frequencies are subsampled, with a note)
RECEPTANCE_TABLE_ROWS = 25


def _warn(warnings) -> None:
    """Print each warning as one ``railnoise: warning: ...`` line on stderr."""
    for w in warnings:
        print(f"railnoise: warning: {w}", file=sys.stderr)


def _receptance_grid(args, spacing: float):
    """Checked frequencies (Hz) and positions (m) of ``railnoise receptance``."""
    lo, hi = RECEPTANCE_F_RANGE_HZ
    for opt, v in (("--fmin", args.fmin), ("--fmax", args.fmax)):
        if not lo <= v <= hi:  # also NaN
            raise CLIError(f"{opt} must be between {lo:g} and {hi:g} Hz, got {v:g}")
    if args.fmax <= args.fmin:
        raise CLIError(f"--fmin/--fmax must satisfy fmin < fmax (Hz), got {args.fmin:g}, {args.fmax:g}")
    if not 1 <= args.n <= MAX_RECEPTANCE_FREQUENCIES:
        raise CLIError(f"--n must be between 1 and {MAX_RECEPTANCE_FREQUENCIES}, got {args.n}")
    pos = args.positions if args.positions else [0.0, spacing / 2]
    if len(pos) > MAX_RECEPTANCE_POSITIONS:
        raise CLIError(f"--positions takes at most {MAX_RECEPTANCE_POSITIONS} positions, got {len(pos)}")
    if len(pos) * args.n > MAX_RECEPTANCE_POINTS:
        raise CLIError(f"--positions × --n is {len(pos)} × {args.n} = {len(pos) * args.n} points; "
                       f"at most {MAX_RECEPTANCE_POINTS} are allowed")
    bad = [x for x in pos if not 0.0 <= x <= spacing]  # also NaN and inf
    if bad:
        raise CLIError(f"--positions must lie in the bay, 0 … {spacing:g} m (support.sleeper_spacing; "
                       f"0 above a sleeper), got {bad[0]:g}")
    f = np.geomspace(args.fmin, args.fmax, args.n) if args.n > 1 else np.array([args.fmin])
    return f, pos


def cmd_receptance(args) -> int:
    track = _scenario(args).track
    f, pos = _receptance_grid(args, track.sleeper_spacing)
    res = track.receptance(f, pos, decay_rate=args.decay_rate)
    _warn(res.warnings)
    if args.format == "json":
        print(json.dumps(res.to_dict()))
        return 0
    # readable table: a subset of frequencies
    idx = np.unique(np.linspace(0, len(f) - 1, min(len(f), RECEPTANCE_TABLE_ROWS)).astype(int))
    if idx.size < len(f):
        print(f"railnoise: note: the table shows {idx.size} of the {len(f)} frequencies "
              "(evenly spaced in log f); --format json gives all of them", file=sys.stderr)
    hdr = "f [Hz]".rjust(10) + "".join(f"|a| x={x:.3f} m [dB re 1 m/N]".rjust(30) for x in res.position_m)
    if args.decay_rate:
        hdr += "DR Bloch [dB/m]".rjust(17) + "DR EN15461 [dB/m]".rjust(19)
    print(hdr)
    mag = res.magnitude_db
    for j in idx:
        row = f"{f[j]:10.1f}" + "".join(f"{mag[i, j]:30.2f}" for i in range(len(res.position_m)))
        if args.decay_rate:
            row += f"{res.decay_rate_db_per_m[j]:17.2f}{res.decay_rate_en15461_db_per_m[j]:19.2f}"
        print(row)
    return 0


def cmd_simulate(args) -> int:
    from .pipeline import simulate
    scenario = _scenario(args)
    sim = scenario.simulation
    over = {}
    if args.speed is not None:
        over["speed"] = args.speed
    if args.excitation is not None:
        over["excitation"] = args.excitation
    if args.model is not None:
        over["model"] = args.model
    if args.duration is not None:
        over["duration"] = args.duration
    if args.dt is not None:
        over["time_step"] = args.dt
    if over:
        sim.update_from_dict(over)
    if args.max_points is not None and args.max_points < 1:
        raise CLIError(f"--max-points must be at least 1, got {args.max_points}")
    res = simulate(scenario)
    _warn(res.warnings)
    if args.format == "json":
        print(json.dumps(res.to_dict(max_points=args.max_points)))
        return 0
    bl = res.band_levels()
    print(f"model {res.model}, excitation {res.excitation}, V = {res.speed_mps:g} m/s, "
          f"V/d = {res.sleeper_passing_hz:.2f} Hz, dt = {res.dt_s:.3g} s")
    print(f"mean force {res.mean_force_n / 1e3:.3f} kN, min {res.contact_force_n.min() / 1e3:.3f} kN, "
          f"max {res.contact_force_n.max() / 1e3:.3f} kN, loss of contact {100 * res.contact_loss_fraction:.2f} %")
    for n in (1, 2, 3, 4):
        print(f"line {n}·V/d = {n * res.sleeper_passing_hz:8.2f} Hz: {res.line_amplitude(n * res.sleeper_passing_hz):10.1f} N")
    print("band [Hz]  force level [dB re 1 N]")
    for fc, L in zip(bl.bands.nominal_hz, bl.level_db):
        print(f"{band_label(fc):>9}  {L:8.1f}" if np.isfinite(L) else f"{band_label(fc):>9}       -")
    return 0


def cmd_sweep(args) -> int:
    from .sweep import expand_cases, run_sweep
    scenario = _scenario(args)
    objs = scenario.objects()
    base = scenario.to_config()
    axes = {}
    if args.speeds:
        axes["simulation.speed"] = args.speeds
    if args.seeds:
        axes["roughness.seed"] = args.seeds
    for item in args.vary:
        if "=" not in item:
            raise CLIError(f"--vary expects OBJECT.NAME=V1,V2,..., not {item!r}")
        key, vals = item.split("=", 1)
        typed = [parse_set([f"{key}={v}"], objs)[key.split(".", 1)[0]][key.split(".", 1)[1]]
                 for v in vals.split(",") if v.strip()]
        axes[key.strip()] = typed
    if not axes:
        raise CLIError("nothing to sweep: give --speeds, --seeds or --vary OBJECT.NAME=V1,V2")
    if args.workers < 1:
        raise CLIError(f"--workers must be >= 1, got {args.workers}")
    if not args.connect_timeout > 0:
        raise CLIError(f"--connect-timeout must be > 0 s, got {args.connect_timeout}")
    cases = expand_cases(axes, base)
    summary = run_sweep(cases, args.output, scheduler=args.scheduler, n_workers=args.workers,
                        progress=not args.quiet, serial=args.serial,
                        connect_timeout=args.connect_timeout)
    summary["output"] = str(args.output)
    if args.format == "json":
        print(json.dumps(summary))
    else:
        print(f"{summary['computed']} cases computed, {summary['skipped']} already in {args.output}, "
              f"{summary['seconds']:.1f} s")
        if summary["summary_file"]:
            print(f"mean and 95 % interval over the roughness seeds: {summary['summary_file']}")
    return 0


def cmd_noise(args) -> int:
    from .study import CASES, speed_study
    scenario = _scenario(args)
    speeds = args.speeds or [12.0, 24.0, 36.0, 48.0, 60.0]
    cases = args.cases or list(CASES)
    if args.workers < 1:
        raise CLIError(f"--workers must be >= 1, got {args.workers}")
    res = speed_study(scenario, speeds, cases, workers=args.workers, seeds=args.seeds)
    _warn(res.warnings)
    if args.format == "json":
        print(json.dumps(res.to_dict(), allow_nan=False))
        return 0
    n = res.n_realisations
    print("A-weighted sound power per wheel/rail contact, dB(A) re 1 pW"
          + (f": mean ± 95 % interval over {n} roughness realisations (seeds "
             + " ".join(str(x) for x in res.seeds) + ")" if n > 1 else ""))
    w = 22 if n == 1 else 26
    print("speed [m/s]".rjust(12) + "".join(c.rjust(w) for c in cases))
    for i, v in enumerate(res.speeds_mps):
        if n == 1:
            print(f"{v:12.1f}" + "".join(f"{res.cases[c]['total_dba'][i]:22.1f}" for c in cases))
        else:
            print(f"{v:12.1f}" + "".join(
                f"{res.cases[c]['total_dba_mean'][i]:.1f} ± {res.cases[c]['total_dba_ci95'][i]:.1f}".rjust(w)
                for c in cases))
    if "roughness" in cases and "roughness+parametric" in cases:
        if n == 1:
            d = res.difference_dba()
            print("moving wheel − moving irregularity [dB(A)]: " + ", ".join(f"{x:+.1f}" for x in d))
        else:
            m, h = res.difference_dba_interval()
            print("moving wheel − moving irregularity [dB(A)]: "
                  + ", ".join(f"{x:+.1f} ± {e:.1f}" for x, e in zip(m, h)))
    return 0


def cmd_passby(args) -> int:
    """``railnoise passby``: L_AF(t), L_pAeq,Tp, TEL, L_pAFmax, SEL and the receiver spectrum."""
    from .passby import passby
    scenario = _scenario(args)
    over = {}
    if args.vehicles is not None:
        over.setdefault("vehicle", {})["n_vehicles"] = args.vehicles
    if args.distance is not None:
        over.setdefault("receiver", {})["distance"] = args.distance
    if args.height is not None:
        over.setdefault("receiver", {})["height"] = args.height
    if args.speed is not None:
        over.setdefault("simulation", {})["speed"] = args.speed
    if over:
        scenario.apply_config(over)  # names the key and unit of a bad value
    res = passby(scenario, args.case)
    _warn(res.warnings)
    if args.format == "json":
        print(json.dumps(res.to_dict(), allow_nan=False))
        return 0
    veh, rec = scenario.vehicle, scenario.receiver
    print(f"pass-by of {veh.n_vehicles} × {veh.length:g} m ({res.n_axles} axles) at {res.speed_mps:g} m/s "
          f"({3.6 * res.speed_mps:.0f} km/h), receiver {rec.distance:g} m from the track centre, "
          f"{rec.height:g} m above the rail head; T_p = {res.pass_by_time_s:.2f} s")
    print(f"L_pAeq,Tp {res.laeq_tp_db:6.1f} dB(A)   TEL {res.tel_db:6.1f} dB(A)   "
          f"L_pAFmax {res.lafmax_db:6.1f} dB(A)   SEL {res.sel_db:6.1f} dB(A)")
    print("TEL by component [dB(A)]: " + ", ".join(f"{k} {v:.1f}" for k, v in res.component_tel_db.items()))
    print("band [Hz]  L_eq,Tp [dB]  decay rate [dB/m]")
    for fc, L, dr in zip(res.band_centre_hz, res.receiver_band_level_db, res.decay_rate_db_per_m):
        lab = band_label(fc)
        print(f"{lab:>9}  {L:12.1f}  {dr:17.2f}" if np.isfinite(L) else f"{lab:>9}             -  {dr:17.2f}")
    return 0


def cmd_serve(args) -> int:
    """``panel serve`` of the app, run in place of this process (``os.execv``).

    The server is this process, not a child: a SIGTERM or Ctrl-C reaches it directly and
    leaves nothing running. Loopback addresses accept the browser's websocket from
    ``localhost`` and ``127.0.0.1``; another address also from itself; ``0.0.0.0`` / ``::``
    (every interface) from any host name.
    """
    import os
    import socket
    from pathlib import Path

    from .serving import serve_arguments
    from .session_pool import ENV as POOL_ENV, checked_size
    if not 0 < args.port < 65536:
        raise CLIError(f"--port must be between 1 and 65535, got {args.port}")
    if not 1 <= args.procs <= 64:
        raise CLIError(f"--procs must be between 1 and 64, got {args.procs}")
    if args.threads < 0:
        raise CLIError(f"--threads must be 0 or more, got {args.threads}")
    try:
        checked_size(args.pool, "--pool")
    except ValueError as exc:
        raise CLIError(str(exc)) from None
    if args.pool and args.procs > 1:
        raise CLIError("--pool needs one server process: use --pool or --procs, not both")
    port, address = args.port, args.address.strip()
    if not address:
        raise CLIError("--address must not be empty (use 0.0.0.0 for every network interface)")
    origins = [f"localhost:{port}", f"127.0.0.1:{port}"]
    if address in ("0.0.0.0", "::"):
        origins = ["*"]  # students type the machine's name or any of its addresses
        url = f"http://{socket.gethostname()}:{port}/app"
        note = (f" (or with this machine's IP address; listening on {address}: anyone on the "
                "network can open it, no authentication, no TLS)")
    elif address in ("127.0.0.1", "localhost", "::1"):
        url, note = f"http://localhost:{port}/app", ""
    else:
        host = f"[{address}]" if ":" in address else address
        origins.append(f"{host}:{port}")
        url = f"http://{host}:{port}/app"
        note = f" (listening on {address}: no authentication, no TLS)"
    app = Path(__file__).resolve().parent / "app.py"
    cmd = [sys.executable, "-m", "panel", "serve", str(app), "--port", str(port),
           "--address", address, *serve_arguments(threads=args.threads, procs=args.procs),
           "--setup", str(app.parent / "serve_setup.py")]
    for origin in origins:
        cmd += ["--allow-websocket-origin", origin]
    if args.show:
        cmd.append("--show")
    env = dict(os.environ, **{POOL_ENV: str(args.pool)})
    print(f"railnoise dashboard: open {url}{note}", flush=True)
    if args.pool:
        print(f"railnoise dashboard: building {args.pool} session(s) ahead once the server runs "
              "(about half a second of CPU each, ≈ 3.5 MB each); pages of the plain address "
              "get one of them", flush=True)
    sys.stderr.flush()
    if os.name == "nt":  # pragma: no cover - no exec that keeps the process on Windows
        import subprocess
        return subprocess.call(cmd, env=env)
    os.execve(sys.executable, cmd, env)
    return 0  # pragma: no cover - not reached


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2
        self.exit(2, f"railnoise: error: {message}\n")


def _examples(*lines: str) -> str:
    """An ``--help`` epilog: the example command lines, one per line."""
    return "examples:\n" + "\n".join(f"  {ln}" for ln in lines)


def _subcommand(sub, name: str, help: str, description: str, examples: tuple[str, ...]):
    """A subcommand parser whose ``--help`` shows its description and example command lines."""
    return sub.add_parser(name, help=help, description=description, epilog=_examples(*examples),
                          formatter_class=argparse.RawDescriptionHelpFormatter)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with all subcommands."""
    p = _Parser(prog="railnoise",
                description="Railway rolling noise workbench (wheel/track parametric excitation).\n"
                            "Every computing command takes --config FILE.json, repeated --set "
                            "OBJECT.NAME=VALUE\nand --format table|json; bad input is one "
                            "'railnoise: error: ...' line, exit status 2.",
                epilog=_examples("railnoise config > default.json",
                                 "railnoise noise --speeds 36 60",
                                 "railnoise wheel-modes --format json",
                                 "railnoise serve",
                                 "railnoise COMMAND --help      (options and examples of a command)"),
                formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser, metavar="COMMAND",
                           help="one of the commands below")

    c = _subcommand(sub, "config", "print the full (default) configuration as JSON",
                    "Print the configuration as JSON: one object per model object (rail, support, "
                    "wheel, ...),\nthe shape --config FILE.json accepts (any subset of keys).",
                    ("railnoise config > default.json",
                     "railnoise config --set support.pad_stiffness=120e6 --config mine.json"))
    c.add_argument("--config", metavar="FILE.json", help="start from this configuration")
    c.add_argument("--set", action="append", default=[], metavar="OBJECT.NAME=VALUE",
                   help="override one parameter, e.g. support.pad_stiffness=120e6 (repeatable)")
    c.set_defaults(func=cmd_config)

    r = _subcommand(sub, "receptance", "point receptance of the periodic track",
                    "Point receptance (m/N) of the infinite periodic track at force positions in a "
                    "sleeper bay,\noptionally with the decay rate (dB/m). The table shows at most "
                    f"{RECEPTANCE_TABLE_ROWS} frequencies;\n--format json gives all of them.",
                    ("railnoise receptance --positions 0 0.3 --fmin 50 --fmax 3000 --n 200",
                     "railnoise receptance --decay-rate --format json > receptance.json"))
    _add_common(r)
    r.add_argument("--positions", type=float, nargs="+", metavar="X",
                   help="force positions in the bay, 0 … d m (0 above a sleeper); default 0 and d/2; "
                        f"at most {MAX_RECEPTANCE_POSITIONS}")
    r.add_argument("--fmin", type=float, default=20.0, help="lowest frequency, Hz (default 20; "
                   f"{RECEPTANCE_F_RANGE_HZ[0]:g} … {RECEPTANCE_F_RANGE_HZ[1]:g})")
    r.add_argument("--fmax", type=float, default=5000.0, help="highest frequency, Hz (default 5000; "
                   f"{RECEPTANCE_F_RANGE_HZ[0]:g} … {RECEPTANCE_F_RANGE_HZ[1]:g})")
    r.add_argument("--n", type=int, default=400, help="number of log-spaced frequencies (default 400; at most "
                   f"{MAX_RECEPTANCE_FREQUENCIES}, and positions × n ≤ {MAX_RECEPTANCE_POINTS}; the "
                   f"table shows {RECEPTANCE_TABLE_ROWS} of them)")
    r.add_argument("--decay-rate", action="store_true", help="add the track decay rate, dB/m")
    r.set_defaults(func=cmd_receptance)

    s = _subcommand(sub, "simulate", "wheel/track interaction in the time domain",
                    "Simulate the wheel rolling on the track (contact force, displacements) in the "
                    "time domain:\nparametric excitation by the sleepers, roughness, or both.",
                    ("railnoise simulate --speed 36 --excitation parametric",
                     "railnoise simulate --model reference --duration 0.5 --format json --max-points 2000"))
    _add_common(s)
    s.add_argument("--speed", type=float, help="train speed, m/s (overrides simulation.speed)")
    s.add_argument("--excitation", choices=("parametric", "roughness", "both"),
                   help="parametric = the sleepers' varying track stiffness only, roughness = "
                        "roughness only, both (overrides simulation.excitation)")
    s.add_argument("--model", choices=("equivalent", "reference", "irregularity"),
                   help="equivalent = moving wheel on the equivalent time-varying track, reference = "
                        "moving Green's function of the exact periodic track, irregularity = moving "
                        "irregularity under a stationary wheel (overrides simulation.model)")
    s.add_argument("--duration", type=float, help="simulated time, s")
    s.add_argument("--dt", type=float, help="largest time step, s")
    s.add_argument("--max-points", type=int, default=None,
                   help="decimate the JSON time histories to at most this many points (≥ 1)")
    s.set_defaults(func=cmd_simulate)

    nz = _subcommand(sub, "noise", "rolling noise vs speed (seed Fig. 8): three cases",
                     "A-weighted sound power per wheel/rail contact against speed for the three "
                     "cases (parametric,\nroughness = moving irregularity, roughness+parametric = "
                     "moving wheel), optionally over\nseveral roughness realisations.",
                     ("railnoise noise --speeds 36 60",
                      "railnoise noise --seeds 1 2 3 --format json > noise.json",
                      "railnoise noise --set radiation.wheel_model=fe"))
    _add_common(nz)
    nz.add_argument("--speeds", type=float, nargs="+", metavar="V", help="speeds, m/s (default 12 24 36 48 60)")
    nz.add_argument("--cases", nargs="+", choices=("parametric", "roughness", "roughness+parametric"),
                    help="cases to compute (default all three)")
    nz.add_argument("--workers", type=int, default=2, help="threads (default 2)")
    nz.add_argument("--seeds", type=int, nargs="+", metavar="S",
                    help="roughness realisations (roughness.seed values): mean and 95 %% interval of "
                         "each total and of the difference (default: roughness.seed only)")
    nz.set_defaults(func=cmd_noise)

    pb = _subcommand(sub, "passby", "train pass-by at a wayside receiver: L_AF(t), L_pAeq,Tp, TEL, "
                                    "L_pAFmax, SEL",
                     "A train pass-by at a wayside receiver: L_AF(t), L_pAeq,Tp, TEL, L_pAFmax, SEL "
                     "and the\nreceiver's one-third-octave spectrum.",
                     ("railnoise passby --speed 36 --distance 7.5 --height 1.2",
                      "railnoise passby --case roughness --vehicles 4 --format json"))
    _add_common(pb)
    pb.add_argument("--speed", type=float, help="train speed, m/s (overrides simulation.speed)")
    pb.add_argument("--vehicles", type=int, help="number of vehicles (overrides vehicle.n_vehicles)")
    pb.add_argument("--distance", type=float, help="receiver distance from the track centre, m "
                    "(overrides receiver.distance; ISO 3095: 7.5)")
    pb.add_argument("--height", type=float, help="receiver height above the rail head, m "
                    "(overrides receiver.height; ISO 3095: 1.2)")
    pb.add_argument("--case", choices=("parametric", "roughness", "roughness+parametric"),
                    help="noise case of the sources (default: the configured simulation)")
    pb.set_defaults(func=cmd_passby)

    sv = _subcommand(sub, "serve", "start the dashboard (panel serve railnoise_app/app.py)",
                     "Start the dashboard server (this process becomes it) and print the URL to "
                     "open.",
                     ("railnoise serve", "railnoise serve --address 0.0.0.0 --port 5006   (a class "
                                         "on the network)",
                      "railnoise serve --address 0.0.0.0 --procs 2   (two processes: a class "
                      "arriving at once waits half as long)",
                      "railnoise serve --address 0.0.0.0 --pool 30   (30 sessions built ahead "
                      "while idle: a class gets its pages at once)"))
    sv.add_argument("--port", type=int, default=5006, help="port (default 5006)")
    sv.add_argument("--address", default="127.0.0.1",
                    help="address to listen on (default 127.0.0.1: this machine only; "
                         "0.0.0.0: every network interface, no authentication)")
    sv.add_argument("--threads", type=int, default=2, help="server worker threads (default 2)")
    sv.add_argument("--procs", type=int, default=1,
                    help="server processes sharing the port (default 1; a class arriving at "
                         "once on a 2-core machine: 2). Each page is answered from a kept "
                         "session and the app is built when its websocket connects")
    sv.add_argument("--pool", type=int, default=0, metavar="N",
                    help="keep N sessions built while the server is idle and answer page "
                         "requests for the plain app URL with them (default 0: none; a class: "
                         "about its size; ≈ 3.5 MB each; one process only, not with --procs)")
    sv.add_argument("--show", action="store_true", help="open a browser")
    sv.set_defaults(func=cmd_serve)

    w = _subcommand(sub, "sweep", "parameter study on Dask, written incrementally (resumable)",
                    "A grid of cases (speeds × seeds × --vary axes), each computed independently on "
                    "Dask; one CSV\nrow per finished case, so a killed sweep restarted with the "
                    "same arguments loses nothing.",
                    ("railnoise sweep --speeds 12 36 60 --seeds 1 2 3 "
                     "--vary support.pad_stiffness=120e6,350e6 --output sweep.csv",
                     "railnoise sweep --speeds 36 --serial --quiet --output one.csv"))
    _add_common(w)
    w.add_argument("--speeds", type=float, nargs="+", metavar="V", help="speeds, m/s")
    w.add_argument("--seeds", type=int, nargs="+", metavar="S",
                   help="roughness realisations (seeds): one row per seed, and with several seeds "
                        "mean and 95 %% interval per case in OUTPUT.summary.csv")
    w.add_argument("--vary", action="append", default=[], metavar="OBJECT.NAME=V1,V2",
                   help="another axis of the grid (repeatable)")
    w.add_argument("--output", required=True, help="CSV file of results (resumed if it exists)")
    w.add_argument("--scheduler", metavar="ADDRESS", help="existing Dask scheduler (default: LocalCluster)")
    w.add_argument("--connect-timeout", type=float, default=5.0, metavar="S",
                   help="seconds to wait for --scheduler before giving up (default 5)")
    w.add_argument("--workers", type=int, default=2, help="LocalCluster worker processes (default 2)")
    w.add_argument("--serial", action="store_true", help="run in this process without Dask")
    w.add_argument("--quiet", action="store_true", help="no progress bar")
    w.set_defaults(func=cmd_sweep)

    for extra in _EXTRA_COMMANDS:
        extra(sub)
    return p


#: hooks for later stages to register subcommands: callables taking the subparsers object
_EXTRA_COMMANDS: list = []


def cmd_auralise(args) -> int:
    """``railnoise auralise``: the pass-by as a calibrated WAV file built from the simulated force."""
    from pathlib import Path

    from .auralise import auralise
    scenario = _scenario(args)
    over = {}
    if args.speed is not None:
        over.setdefault("simulation", {})["speed"] = args.speed
    if args.distance is not None:
        over.setdefault("receiver", {})["distance"] = args.distance
    if args.seed is not None:
        over.setdefault("roughness", {})["seed"] = args.seed
    if over:
        scenario.apply_config(over)  # names the key and unit of a bad value
    out = Path(args.output)
    if out.suffix.lower() != ".wav":
        raise CLIError(f"--output must name a .wav file, not {args.output!r}")
    if not out.parent.is_dir():
        raise CLIError(f"--output: directory {str(out.parent)!r} does not exist")
    res = auralise(scenario, args.excitation, duration_s=args.duration, output=out,
                   sample_rate_hz=args.sample_rate, calibration_pa=args.calibration)
    _warn(res.warnings)
    if args.format == "json":
        print(json.dumps(res.to_dict(), allow_nan=False))
        return 0
    print(f"wrote {res.wav_path}: {res.duration_s:.2f} s at {res.sample_rate_hz:g} Hz, {res.excitation} "
          f"excitation, {res.speed_mps:g} m/s, seed {res.seed}; full scale 1.0 = "
          f"{res.calibration_pa_per_unit:.4g} Pa, peak {res.peak_full_scale:.3f}")
    print(f"L_Aeq over the signal {res.laeq_db:6.1f} dB(A) (signal from t = {res.start_time_s:.2f} s; "
          f"T_p = {res.pass_by_time_s:.2f} s)")
    print("band [Hz]  L_eq [dB]")
    for fc, L in zip(res.band_centre_hz, res.receiver_band_level_db):
        print(f"{band_label(fc):>9}  {L:9.1f}" if np.isfinite(L) else f"{band_label(fc):>9}          -")
    return 0


def _add_auralise_parser(sub) -> None:
    au = _subcommand(sub, "auralise", "hear a pass-by: a calibrated WAV file built from the simulated "
                                      "contact force",
                     "The pass-by as a calibrated WAV file (32-bit float) built from the simulated "
                     "contact force:\nevery contact moved past the listener with Doppler and "
                     "spreading.",
                     ("railnoise auralise --speed 36 --output passby.wav",
                      "railnoise auralise --excitation roughness --duration 5 --output rough.wav"))
    _add_common(au)
    au.add_argument("--speed", type=float, help="train speed, m/s (overrides simulation.speed)")
    au.add_argument("--excitation", choices=("both", "roughness", "parametric"), default="both",
                    help="both = moving wheel with roughness (default), roughness = moving irregularity, "
                         "parametric = moving wheel without roughness")
    au.add_argument("--output", required=True, metavar="FILE.wav", help="WAV file to write (32-bit float)")
    au.add_argument("--duration", type=float, metavar="S",
                    help="signal length, s, centred on the pass-by (default T_p + 3 s; 0.5 … 60)")
    au.add_argument("--distance", type=float, help="receiver distance from the track centre, m "
                    "(overrides receiver.distance; ISO 3095: 7.5)")
    au.add_argument("--seed", type=int, help="roughness realisation (overrides roughness.seed)")
    au.add_argument("--sample-rate", type=float, default=44100.0, help="sample rate, Hz (default 44100)")
    au.add_argument("--calibration", type=float, metavar="PA",
                    help="sound pressure of a full-scale sample 1.0, Pa (default 63.2 Pa = 130 dB, the "
                         "same for every run so files compare)")
    au.set_defaults(func=cmd_auralise)


_EXTRA_COMMANDS.append(_add_auralise_parser)


#: Largest ``railnoise wheel-modes --section`` file, bytes (the limit of
#: ``wheel_fe.section_custom_csv``, :func:`railnoise_app.physics.wheel_fe.parse_section_csv`).
MAX_SECTION_FILE_BYTES = 100_000


def _read_section_file(path: str) -> str:
    """The text of a ``--section`` file: size-limited, UTF-8, not empty (else :class:`CLIError`)."""
    from pathlib import Path

    from .physics.textinput import checked_text
    p = Path(path)
    if not p.is_file():
        raise CLIError(f"--section: {'is a directory' if p.is_dir() else 'file not found'}: {path}")
    try:
        with open(p, "rb") as fh:
            data = fh.read(MAX_SECTION_FILE_BYTES + 1)  # never reads a huge file whole
    except OSError as exc:
        raise CLIError(f"--section: cannot read {path}: {exc.strerror or exc}") from None
    return checked_text(data, source=f"--section {p.name}", max_bytes=MAX_SECTION_FILE_BYTES,
                        error=CLIError, what="section CSV")


def cmd_wheel_modes(args) -> int:
    """``railnoise wheel-modes``: the FE wheel's modes and its receptance at the contact."""
    from .physics.wheel_fe import available_sections
    from .wheel_report import wheel_modes_report, wheel_modes_table
    scenario = _scenario(args)
    over = {}
    if args.preset is not None:
        presets = available_sections()
        if args.preset not in presets:
            raise CLIError(f"--preset must be one of {', '.join(presets)} (wheel_fe.section), "
                           f"not {args.preset!r}; a section of your own: --section FILE.csv")
        over["section"] = args.preset
    if args.section is not None:
        over["section"] = "custom"
        over["section_custom_csv"] = _read_section_file(args.section)
    if args.boundary is not None:
        over["boundary"] = args.boundary
    if args.nmax is not None:
        lo, hi = scenario.wheel_fe.param["n_max"].bounds
        if not lo <= args.nmax <= hi:
            raise CLIError(f"--nmax must be between {lo} and {hi} (wheel_fe.n_max, nodal diameters), "
                           f"got {args.nmax}")
        over["n_max"] = args.nmax
    if args.fmax is not None:
        over["f_max"] = args.fmax
    if over:
        try:
            scenario.apply_config({"wheel_fe": over})  # names the key and unit of a bad value
        except ConfigError as exc:
            if args.section is None:
                raise
            raise CLIError(f"--section {args.section}: {exc}") from None
    report = wheel_modes_report(scenario.wheel_fe)
    _warn(report["warnings"])
    if args.format == "json":
        print(json.dumps(report, allow_nan=False))
        return 0
    print(wheel_modes_table(report))
    return 0


def _add_wheel_modes_parser(sub) -> None:
    from .physics.wheel_fe import BOUNDARIES, available_sections
    wm = _subcommand(
        sub, "wheel-modes", "modes of the axisymmetric FE wheel and its receptance at the contact",
        "Natural frequencies, mode families, nodal circles, modal masses at the contact and damping "
        "of the\naxisymmetric finite-element wheel (wheel_fe), and its vertical, lateral and cross "
        "receptance at\nthe contact by one-third-octave band. A mode of order n >= 1 stands for "
        "two (cos and sin nθ).\nThe FE takes 1-2 s, then it is cached in the process.",
        ("railnoise wheel-modes",
         "railnoise wheel-modes --preset wheel_840mm --format json > modes.json",
         "railnoise wheel-modes --boundary free --nmax 2   (six rigid-body modes near 0 Hz)",
         "railnoise wheel-modes --section my_wheel.section.csv --set wheel_fe.contact_offset=0.02"))
    _add_common(wm)
    src = wm.add_mutually_exclusive_group()
    src.add_argument("--preset", metavar="NAME",
                     help="shipped cross-section (sets wheel_fe.section): "
                          + ", ".join(available_sections()))
    src.add_argument("--section", metavar="FILE.csv",
                     help="cross-section polygon of your own (sets wheel_fe.section=custom and "
                          "wheel_fe.section_custom_csv): '# source: ...' line(s), header r_m,z_m, "
                          f"one vertex per row in m, z = 0 the web plane; at most "
                          f"{MAX_SECTION_FILE_BYTES // 1000} kB")
    wm.add_argument("--boundary", choices=BOUNDARIES,
                    help="hub_clamped = bore fixed (default), free = free body (verification: six "
                         "rigid-body modes at 0 Hz); sets wheel_fe.boundary")
    wm.add_argument("--nmax", type=int, metavar="N",
                    help="highest circumferential order n, nodal diameters (wheel_fe.n_max, default 10)")
    wm.add_argument("--fmax", type=float, metavar="HZ",
                    help="highest natural frequency kept, Hz (wheel_fe.f_max, default 6000)")
    wm.set_defaults(func=cmd_wheel_modes)


_EXTRA_COMMANDS.append(_add_wheel_modes_parser)


def main(argv=None) -> int:
    """Entry point of the ``railnoise`` console script.

    Bare ``railnoise`` prints the help (usage, commands, examples) on stderr and returns 2, the
    status of every usage error; ``railnoise --help`` prints it on stdout (status 0).
    """
    parser = build_parser()
    argv = sys.argv[1:] if argv is None else list(argv)
    if not argv:  # bare ``railnoise``: the usage and the commands, as a usage error (exit 2)
        parser.print_help(sys.stderr)
        return 2
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except (ConfigError, CLIError, ValueError) as exc:
        msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        print(f"railnoise: error: {msg}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
