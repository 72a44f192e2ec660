"""Stage `evaluate`: trained learners, greedy and final policy, from many starts (no learning)."""

import json
from pathlib import Path

from homing.errors import exit_on_error
from homing.experiment.evaluate import evaluate
from homing.experiment.inputs import Inputs, stage_parser
from homing.experiment.train import write_tsv


@exit_on_error
def main() -> None:
    parser = stage_parser(__doc__)
    parser.add_argument("--train", type=Path, required=True, help="the train stage's run")
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--metrics", type=Path, required=True)
    args = parser.parse_args()

    inputs = Inputs.from_args(args)
    result = evaluate(inputs, args.train, args.out)

    args.metrics.parent.mkdir(parents=True, exist_ok=True)
    args.metrics.write_text(json.dumps(result.summary, indent=2) + "\n")
    write_tsv(args.out / "episodes.tsv", result.rows)
    (args.out / "starts.json").write_text(json.dumps(result.starts, indent=1) + "\n")
    for policy in inputs.params.evaluate.policies:
        s = result.summary[policy]
        print(
            f"evaluate[{policy}]: success {s['success_rate']:.0%}, from the training start "
            f"{s['training_start_successes']}/{s['trials']}, SPL {s['spl']:.2f}, "
            f"false terminations {s['false_terminations']}"
        )


if __name__ == "__main__":
    main()
