"""Stage `baselines`: policies that do not learn (random walk, image-difference descent, the
planner) and deep-RL policies trained on our env (PPO on pixels, PPO and DQN on our features)
on the held-out yardstick, judged and summarised as the evaluate stage does."""

import json
from pathlib import Path

from homing.errors import exit_on_error
from homing.experiment.baselines import baselines
from homing.experiment.inputs import Inputs, stage_parser
from homing.experiment.stats import shown
from homing.experiment.train import write_tsv


@exit_on_error
def main() -> None:
    parser = stage_parser(__doc__)
    parser.add_argument("--heldout", type=Path, required=True, help="the heldout stage's yardstick")
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--metrics", type=Path, required=True)
    args = parser.parse_args()

    inputs = Inputs.from_args(args)
    result = baselines(inputs, args.heldout, args.out)

    args.out.mkdir(parents=True, exist_ok=True)  # episodes are not logged: only the tables
    write_tsv(args.out / "episodes.tsv", result.rows)
    if result.catchment:
        write_tsv(args.out / "catchment.tsv", result.catchment)
    args.metrics.parent.mkdir(parents=True, exist_ok=True)
    args.metrics.write_text(json.dumps(result.summary, indent=2) + "\n")
    for name in inputs.params.baselines.run:
        e = result.summary[name]
        line = (
            f"baselines[{name}, {len(e['seeds'])} run(s)]: held-out success "
            f"{shown(e['heldout']['success'])}, SPL {shown(e['heldout']['spl'])}, "
            f"false terminations {e['false_terminations']}"
        )
        if e["catchment"]:
            line += f", catchment {shown(e['catchment']['share'])} of the grid"
        print(line)
    for kind, e in result.summary.get("deep", {}).get("kinds", {}).items():
        reached = e["steps_to_goal"]
        goal = "not within budget" if reached is None else f"at {reached} env steps"
        print(
            f"baselines.deep[{kind}, {len(e['seeds'])} seeds, {e['budget']} env steps each]: "
            f"held-out success {shown(e['heldout']['success'])}, SPL {shown(e['heldout']['spl'])}; "
            f"80 % held-out success {goal}"
        )


if __name__ == "__main__":
    main()
