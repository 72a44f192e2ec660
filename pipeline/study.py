"""Stage `study`: variants × seeds × episodes of `study.design`, ranked by IQM with intervals."""

from pathlib import Path

from homing.analysis.figures import study_intervals
from homing.analysis.report import study_markdown
from homing.errors import exit_on_error
from homing.experiment.inputs import Inputs, stage_parser
from homing.experiment.study import study
from homing.experiment.train import writing_results
from homing.files import write_json, write_text


@exit_on_error
def main() -> None:
    parser = stage_parser(__doc__)
    parser.add_argument("--heldout", type=Path, required=True, help="the heldout stage's yardstick")
    parser.add_argument("--out", type=Path, required=True, help="run directories (persisted)")
    parser.add_argument("--metrics", type=Path, required=True)
    parser.add_argument("--report", type=Path, required=True)
    parser.add_argument("--figure", type=Path, required=True)
    args = parser.parse_args()

    inputs = Inputs.from_args(args)
    result = study(inputs, args.heldout, args.out)

    with writing_results("study"):  # a full disk here: the trials are finished and kept
        args.metrics.parent.mkdir(parents=True, exist_ok=True)
        write_json(args.metrics, result)
        study_intervals(result, args.figure)
        write_text(args.report, study_markdown(result, args.figure.name))
    for measure, r in result["rankings"].items():
        order = ", ".join(
            f"{row['variant']}"
            + ("" if row["verdict"] in ("reference", "not resolved") else f" ({row['verdict']})")
            for row in r["ranking"]
        )
        print(f"study[{measure}]: {order}")


if __name__ == "__main__":
    main()
