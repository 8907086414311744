"""`bob-sim adaptive`: probes of the adaptive rules (docs/ADAPTIVE.md): where they put kappa, and their tuning."""

import argparse

from bob_interfaces.validation import check_int
from bob_sim.experiments import adaptive_study as study


def add_parser(commands: argparse._SubParsersAction) -> None:
    parser = commands.add_parser("adaptive", help="probe and tune the adaptive rules (docs/ADAPTIVE.md)",
                                 description=study.__doc__.split("\n\n")[0])  # fmt: skip
    actions = parser.add_subparsers(dest="action", required=True, metavar="ACTION")
    probe = actions.add_parser("probe", help="Xi, Theta and kappa of each rule by sea condition")
    probe.add_argument("--steps", type=int, default=25_000)
    probe.add_argument("--replicas", type=int, default=2)
    probe.add_argument("--seed", type=int, default=7)
    probe.add_argument("--fast", type=int, default=15, help="BoB-1 of 50 (default 15)")
    probe.add_argument("--targets", type=int, default=1)
    probe.add_argument("--fixed-k", type=int, default=10, help="the fixed k each condition is compared with")
    tune = actions.add_parser("tune", help="the anchored rule's options against the best fixed k (tuning conditions)")
    tune.add_argument("--steps", type=int, default=25_000)
    tune.add_argument("--replicas", type=int, default=2)
    tune.add_argument("--seed", type=int, default=11)
    tune.add_argument("--k-ref", type=float, nargs="+", default=[8.0, 10.0, 12.0, 14.0])
    tune.add_argument("--fall", type=float, nargs="+", default=[0.2, 0.4, 0.6])
    tune.add_argument("--band", type=float, nargs="+", default=[1.5, 2.0, 3.0])
    parser.set_defaults(handler=handle)


def handle(args: argparse.Namespace) -> int:
    check_int("--steps", args.steps, 1)
    check_int("--replicas", args.replicas, 1)
    if args.action == "probe":
        check_int("--fast", args.fast, 0, 50)
        common = {"fleet.fast": args.fast, "targets.count": args.targets, "agent.t_mem": 20,
                  "run.replicas": args.replicas, "run.seed": args.seed}  # fmt: skip
        print(f"{args.fast} BoB-1 + {50 - args.fast} BoB-0, J = {args.targets}, {args.steps:,} steps, "
              f"{args.replicas} replicas, seed {args.seed}")  # fmt: skip
        rules = {"engagement": {"agent.adapt": "engagement"}, "anchored": {"agent.adapt": "anchored"},
                 f"k = {args.fixed_k}": {"fleet.k": args.fixed_k}}  # fmt: skip
        for name, change in study.CONDITIONS.items():
            for label, rule in rules.items():
                found = study.probe({**common, **change, **rule}, args.steps)
                print(f"{name:14s} {label:10s} Xi {found.xi:.3f}  Theta {found.theta:.3f}  kappa "
                      f"{_spread(found.kappa)} (tracking {_spread(found.tracking)}, searching "
                      f"{_spread(found.searching)})", flush=True)  # fmt: skip
        return 0
    print(f"{len(study.adaptive.TUNING)} tuning conditions, {args.steps:,} steps, {args.replicas} replicas, "
          f"seed {args.seed}")  # fmt: skip
    rules = study.anchored_rules(args.k_ref, args.fall, args.band)
    for found in study.tune(rules, args.steps, args.replicas, args.seed):
        print(f"{found.label:44s} min {found.worst:.2f}  mean {found.mean:.3f}  >= 0.95: "
              f"{found.reaching()}/{len(found.ratios)}")  # fmt: skip
    return 0


def _spread(values: tuple[float, float, float] | None) -> str:
    return "/".join(f"{v:.1f}" for v in values) if values else "-"
