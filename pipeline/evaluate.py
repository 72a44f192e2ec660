"""Stage `evaluate`: a trained run on the held-out yardstick, greedy and final policy (no learning).

Any run directory can be measured: `--train` names it (the train stage's `data/train` in the
pipeline; a paper-scale run of the paper's configuration, say, by hand).
"""

from pathlib import Path

from homing.errors import exit_on_error
from homing.experiment.evaluate import evaluate
from homing.experiment.inputs import Inputs, stage_parser
from homing.experiment.stats import shown
from homing.experiment.train import write_tsv
from homing.files import write_json


@exit_on_error
def main() -> None:
    parser = stage_parser(__doc__)
    parser.add_argument("--heldout", type=Path, required=True, help="the heldout stage's yardstick")
    parser.add_argument("--train", type=Path, required=True, help="a trained run directory")
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--metrics", type=Path, required=True)
    args = parser.parse_args()

    inputs = Inputs.from_args(args)
    result = evaluate(inputs, args.heldout, args.train, args.out)

    args.metrics.parent.mkdir(parents=True, exist_ok=True)
    write_json(args.metrics, result.summary)
    write_tsv(args.out / "episodes.tsv", result.rows)
    write_tsv(args.out / "catchment.tsv", result.catchment)
    s = result.summary
    for policy in inputs.params.evaluate.policies:
        e = s[policy]
        print(
            f"evaluate[{s['run']['name']}, {policy}]: "
            f"held-out success {shown(e['heldout']['success'])}, "
            f"SPL {shown(e['heldout']['spl'])}, from the training start "
            f"{e['training_start_successes']}/{e['trials']}, "
            f"false terminations {e['false_terminations']}"
        )
    if s["catchment"]:
        print(
            f"evaluate[{s['run']['name']}]: catchment {shown(s['catchment']['share'])} of the grid"
        )
    st = s["stability"]
    print(
        f"evaluate[{s['run']['name']}]: {st['stable_trials']}/{st['n_trials']} trials stable, "
        f"{st['converged_trials_old_test']}/{st['n_trials']} pass the old convergence test"
    )


if __name__ == "__main__":
    main()
