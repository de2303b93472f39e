"""``traj5455 simulate``: each method executed by the planner runtime on the simulated
gantry, and the vibration it leaves (the paper's measured Fig. 3 and Tables 2 and 3)."""

from __future__ import annotations

import argparse

from traj5455_ros.cases.case_file import load_case_file
from traj5455_ros.simulation.closed_loop import SETTLE_TIME
from traj5455_ros.simulation.method_comparison import simulate_methods

from .arguments import (GANTRY_CONFIG, PLANNER_CONFIG, add_comparison_arguments, joint_to_plot,
                        node_file_setup)
from .errors import naming_the_case, no_method_completed
from .output import print_report
from .plotting import plot_simulation
from .tables import simulation_document, simulation_table

DESCRIPTION = f"""\
Run a via-point case in closed loop, once per method (a repetitive case runs as the
planner's repetitive task): the planner runtime plans it for minimum time and streams it
at its publish_rate, the simulated gantry (a second-order
servo per axis carrying a lightly damped end-effector mode) follows at its state_rate
and feeds its position back, all in simulated time. Prints per method: execution time,
RMS and peak end-effector acceleration during the motion (Euclidean norm over the axes),
the residual vibration (peak end-effector acceleration in the {SETTLE_TIME:g} s after
arrival), the tracking error (largest |plan - position| of any joint) and the final
position error. The nodes' parameters are read from the same files the demo launch
passes them (the case sets joints, limits and the gantry's start).

exit status: 0 if at least one method completed; 1 if none did (the planner rejected or
aborted each: the reasons are printed); 2 for bad input (one line naming the field)."""


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "simulate", help="run each method on the simulated gantry and compare vibration",
        description=DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_comparison_arguments(
        parser, "run", "end-effector acceleration",
        json_fields="case, joint_names, units, publish_rate, state_rate and results, a list "
        "with per method its figures and outcome, or its error",
        drawing="one axis's end-effector acceleration, one line per method, over the motion "
        "and after arrival")
    parser.add_argument("--planner-config", metavar="FILE",
                        help=f"ROS parameter file of the planner (default: the shipped "
                        f"config/{PLANNER_CONFIG})")
    parser.add_argument("--gantry-config", metavar="FILE",
                        help=f"ROS parameter file of the gantry (default: the shipped "
                        f"config/{GANTRY_CONFIG})")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    case = load_case_file(args.case)
    joint = joint_to_plot(args, case)
    setup = node_file_setup(case, args.planner_config, args.gantry_config)
    with naming_the_case(args.case):
        results = simulate_methods(case, args.methods, setup)
        error = no_method_completed(results)
        if error:
            raise error
    if args.plot:
        plot_simulation(args.plot, case, results, joint)
    print_report(args, simulation_table(case, results, setup),
                 simulation_document(case, results, setup))
    return 0
