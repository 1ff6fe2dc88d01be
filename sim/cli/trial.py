"""``epso-sim trial``: plan, drive the paths under physics, write result.json and recordings."""

from __future__ import annotations

import argparse
import errno
import sys
from pathlib import Path

from epso.errors import InputError
from sim.cli.args import (
    EXIT_FAILURE,
    EXIT_OK,
    IMAGE_SUFFIXES,
    PLANNERS_HELP,
    TIMESTEP_HELP,
    add_params,
    add_scenario,
    add_seed,
    check_output_dir,
    check_output_file,
    parse_params,
    planner_list,
    positive_float,
    timestep_seconds,
    warn_first_run,
)

LONG_TRIAL_S = 30.0
"""Off a terminal, a trial that has run this long (wall) prints a progress line every tenth of its limit."""


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``trial`` subcommand."""
    p = sub.add_parser(
        "trial",
        help="run planned paths under MuJoCo physics and measure what happened",
        description="Plan, then drive every robot along its path with pure pursuit and rangefinder "
        "avoidance under MuJoCo contact dynamics (or the kinematic twin). Writes DIR/result.json "
        "(DIR/<planner>/result.json for a comma list of planners). Exit 1 if a trial does not succeed.",
    )
    add_scenario(p)
    p.add_argument("--planner", help=PLANNERS_HELP + "; or a comma list of them (required unless --plan-file)")
    add_seed(p)
    p.add_argument("--out", metavar="DIR", help="write DIR/result.json (default: print only)")
    p.add_argument("--dynamics", default="mujoco", metavar="NAME",
                   help="physics backend: mujoco (default) or kinematic (the ideal unicycle twin); "
                   "any registered with sim.backends.register_backend")
    p.add_argument("--time-limit", type=positive_float, default=None, metavar="S",
                   help="sim seconds (default: 3 x the longest path at cruise speed)")
    p.add_argument("--timestep", type=timestep_seconds, default=None, metavar="S",
                   help=TIMESTEP_HELP + " (default: the documented step, "
                   "docs/trials.md \"Timestep\")")
    p.add_argument("--avoidance", default=None, metavar="MODE",
                   help="yield (the default; none for a MAPF plan: --plan-file or a mapf- planner), thesis, "
                   "none or orca ("
                   "thesis: random turn, thesis 3.3.2; orca: optimal reciprocal collision avoidance); "
                   "any registered with sim.avoidance.register_avoidance (the registry is not imported "
                   "for --help: start-up stays light)")
    p.add_argument("--coordination", choices=("none", "priority"), default="none",
                   help="priority: time the paths in space-time before driving (prioritized planning, "
                   "docs/coordination.md); none (default)")
    p.add_argument("--priority", choices=("scenario", "longest-first"), default="scenario",
                   help="planning order for --coordination priority: scenario order (default) or the "
                   "longest path first")
    p.add_argument("--exit-zero", action="store_true",
                   help="exit 0 when every trial ran, whatever its status (a stuck or colliding robot is a "
                   "result, not an error: for demos and scripts that read result.json); bad input still exits 2")
    p.add_argument("--drive-anyway", action="store_true",
                   help="drive robots whose plan does not reach the goal (default: they stay put and the "
                   "trial reports plan_failed for them before any physics)")
    p.add_argument("--record", metavar="PATH.rrd", help="write a rerun recording (open: rerun PATH.rrd)")
    p.add_argument("--mcap", metavar="PATH.mcap",
                   help="write the trial as MCAP with Foxglove schemas (open in Foxglove, PlotJuggler or "
                   "`rerun mcap convert`; docs/mcap.md)")
    p.add_argument("--plot", metavar="TRIAL.png",
                   help="write a figure of the map: each robot's planned path dashed, its driven trajectory "
                   "solid, where avoidance switched on, contacts and stops (several planners: one PNG each)")
    _add_mapf_and_realism(p)
    p.set_defaults(func=run)


def _add_mapf_and_realism(p: argparse.ArgumentParser) -> None:
    """The options of executing external MAPF plans (docs/mapf.md) and of real robots (docs/realism.md)."""
    p.add_argument("--plan-file", metavar="FILE",
                   help="execute a MAPF plan made elsewhere (checked against the map first; docs/mapf.md)")
    p.add_argument("--plan-format", choices=("smart", "json"), default=None,
                   help="smart: SMART's 'Agent i:(x,y,t)->...' lines; json: our plan JSON (default: json for "
                   "a .json file, else smart)")
    p.add_argument("--plan-flip", action="store_true",
                   help="the SMART plan's pairs are (row, column), not (x, y)")
    p.add_argument("--execution", default="auto", metavar="MODE",
                   help="how a timed plan is executed: adg (action dependency graph: robots wait for the "
                   "robots scheduled before them), clock (absolute timing) or auto (the default: adg for MAPF "
                   "grid plans, i.e. --planner mapf-* or --plan-file; clock for --coordination priority, whose "
                   "results stay as they were; docs/mapf.md)")
    p.add_argument("--delays", default=None, metavar="P,S",
                   help="inject stalls: at each action each robot stalls S seconds with probability P (seeded)")
    p.add_argument("--realism", default=None, metavar="LEVEL",
                   help="real-robot sensing and actuation: none (default: the perfect robot), nominal, double or "
                   "harsh (sim.realism presets; the scenario's realism: block otherwise); tune one part with "
                   "--param realism.KEY=VALUE")
    p.add_argument("--localisation", default=None, metavar="NAME",
                   help="what the controller believes the pose is: truth (default), odometry, ekf or amcl")
    add_params(p, "a planner parameter, realism.KEY a realism one, or trial.KEY a trial setting "
               "(time_limit, control_rate_hz, stuck_time_s: the sweep files' trial.K)")


def run(args: argparse.Namespace) -> int:
    """Check every output, then run one trial per planner; print the table; exit 1 if any failed."""
    planners = _planners(args)
    from sim.realism.config import split_realism_params
    from sim.trial.settings import split_trial_params

    overrides, realism_params = split_realism_params(parse_params(args.param))
    overrides, args.trial_params = split_trial_params(overrides)
    if "time_limit_s" in args.trial_params and args.time_limit is not None:
        raise InputError("--param trial.time_limit: also given as --time-limit (give one)")
    records = record_paths(args.record, planners)
    mcaps = mcap_paths(args.mcap, planners)
    plots = plot_paths(args.plot, planners)
    outs = result_paths(args.out, planners)

    from epso.planners import planner_spec
    from epso.scenario.model import load_scenario
    from sim.cli.locks import locked_outputs

    for name in planners if not args.plan_file else ():
        planner_spec(name)
    s = load_scenario(args.scenario)
    args.plan = _read_plan(args, s)
    warn_first_run()
    locks = [("--out", p) for p in (outs or {}).values()] + [("--record", p) for p in (records or {}).values()]
    locks += [("--mcap", p) for p in (mcaps or {}).values()]
    with locked_outputs(locks):
        from sim.realism.config import realism_config

        realism_config(s, args.realism, args.localisation, realism_params)  # bad input: before any work
        results = [_one_trial(args, s, name, records, outs, overrides, plots, mcaps, realism_params)
                   for name in planners]
    from sim.trial import results_table

    print(results_table(results))
    if args.out:
        print(f"results: {args.out}")
    for name, path in (records or {}).items():
        print(f"recording ({name}): {path}")
    for name, path in (mcaps or {}).items():
        print(f"mcap ({name}): {path}")
    for name, path in (plots or {}).items():
        print(f"figure ({name}): {path}")
    code = _report_failures(results)
    return EXIT_OK if args.exit_zero else code


def _one_trial(args, s, name: str, records, outs, overrides: dict, plots=None, mcaps=None,  # noqa: ANN001, ANN202
               realism_params=None):
    """Run one planner's trial (with its recorders and progress bar); write its figure and result.json."""
    from sim.cli.progress import sim_time_bar
    from sim.trial import run_settings, run_trial, write_result

    observer = None
    if records:
        from sim.recording import TrialRecorder

        observer = TrialRecorder(records[name])
    if mcaps:
        from sim.export.mcap_recorder import McapRecorder
        from sim.trial.observer import Observers

        observer = Observers(observer, McapRecorder(mcaps[name]))
    from sim.trial.jit_clock import JitClock

    with sim_time_bar(f"{name} seed {args.seed}", lines=True, after_s=LONG_TRIAL_S) as progress, JitClock() as jit:
        settings = run_settings(**{
            "dynamics": args.dynamics, "time_limit_s": args.time_limit, "timestep_s": args.timestep,
            "avoidance": args.avoidance, "coordination": args.coordination, "priority": args.priority,
            "drive_anyway": args.drive_anyway, "execution": args.execution, "delays": args.delays_value,
            "realism": args.realism, "localisation": args.localisation, "realism_params": realism_params,
            "planner": overrides, **args.trial_params})
        result = run_trial(s, name, args.seed, settings=settings, observer=observer, progress=progress, plan=args.plan)
    if jit.seconds > 0.5:
        print(f"note: {jit.seconds:.1f} s of numba kernel compile/load, left out of wall_time_s", file=sys.stderr)
    if plots:
        _plot(result, s, plots[name])
    if outs:
        try:
            write_result(result, outs[name])
        except OSError as exc:
            if exc.errno == errno.ENOSPC:
                raise
            raise InputError(f"{outs[name]}: cannot write ({exc.strerror})") from None
    return result


def _planners(args: argparse.Namespace) -> list[str]:
    """The planners to run (``plan-file`` for a given plan); the execution options checked."""
    from sim.execution import EXECUTIONS, parse_delays

    if args.execution != "auto":
        EXECUTIONS.check(args.execution)
    args.delays_value = parse_delays(args.delays)
    if args.plan_file:
        if args.planner:
            raise InputError("--planner: not with --plan-file (the plan is given)")
        planners = ["plan-file"]
    elif not args.planner:
        raise InputError("--planner: required (or --plan-file)")
    else:
        planners = planner_list(args.planner)
    if args.avoidance is None:
        mapf = args.plan_file or all(n.startswith("mapf-") for n in planners)
        args.avoidance = "none" if mapf else "yield"
    return planners


def _read_plan(args: argparse.Namespace, scenario):  # noqa: ANN001, ANN202
    """The --plan-file's checked, timed plan (None without one)."""
    if not args.plan_file:
        return None
    from epso.mapf import read_plan_file

    fmt = args.plan_format or ("json" if args.plan_file.endswith(".json") else "smart")
    return read_plan_file(Path(args.plan_file), fmt, scenario, args.plan_flip)


def _report_failures(results: list) -> int:
    """Name every trial that did not succeed on stderr; the exit code (1 if any)."""
    failed = [r for r in results if r.status != "success"]
    if failed and len(results) > 1:
        print(f"{len(results) - len(failed)} of {len(results)} trials succeeded", file=sys.stderr)
    for r in failed:
        print(f"trial did not succeed: {r.planner} ended {r.status}: {r.message}", file=sys.stderr)
    return EXIT_FAILURE if failed else EXIT_OK


def plot_paths(plot: str | None, planners: list[str]) -> dict[str, Path] | None:
    """One figure per planner (PATH, or PATH with -<planner> before .png), checked before any work."""
    if not plot:
        return None
    check_output_file(plot, "--plot", IMAGE_SUFFIXES)
    if len(planners) == 1:
        return {planners[0]: Path(plot)}
    stem = plot[: -len(".png")]
    return {name: check_output_file(f"{stem}-{name}.png", "--plot", IMAGE_SUFFIXES) for name in planners}


def _plot(result, scenario, path: str) -> None:  # noqa: ANN001
    """Draw the trial figure from the result JSON (what a stored result.json holds)."""
    from sim.viz.trial_figure import plot_trial

    try:
        plot_trial(result.to_dict(), scenario, path)
    except OSError as exc:
        if exc.errno == errno.ENOSPC:  # a full disk is not bad input: exit 1 (sim.cli)
            raise
        raise InputError(f"{path}: cannot write ({exc.strerror})") from None


def record_paths(record: str | None, planners: list[str]) -> dict[str, Path] | None:
    """One .rrd per planner: PATH itself for one planner, PATH with -<planner> before .rrd for several."""
    if not record:
        return None
    check_output_file(record, "--record", (".rrd",))
    if len(planners) == 1:
        return {planners[0]: Path(record)}
    stem = record[: -len(".rrd")]
    return {name: check_output_file(f"{stem}-{name}.rrd", "--record", (".rrd",)) for name in planners}


def mcap_paths(mcap: str | None, planners: list[str]) -> dict[str, Path] | None:
    """One .mcap per planner: PATH itself for one planner, PATH with -<planner> before .mcap for several."""
    if not mcap:
        return None
    check_output_file(mcap, "--mcap", (".mcap",))
    if len(planners) == 1:
        return {planners[0]: Path(mcap)}
    stem = mcap[: -len(".mcap")]
    return {name: check_output_file(f"{stem}-{name}.mcap", "--mcap", (".mcap",)) for name in planners}


def result_paths(out: str | None, planners: list[str]) -> dict[str, Path] | None:
    """DIR/result.json for one planner, DIR/<planner>/result.json for several (checked writable)."""
    if not out:
        return None
    base = check_output_dir(out, "--out")
    if len(planners) == 1:
        return {planners[0]: check_output_file(base / "result.json", "--out")}
    return {name: check_output_file(base / name / "result.json", "--out") for name in planners}
