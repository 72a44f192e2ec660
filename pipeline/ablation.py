"""Stage `ablation`: ours, the paper as written, and ours with one change each (params)."""

from pathlib import Path

from homing.analysis.figures import ablation_bars
from homing.analysis.report import ablation_markdown
from homing.errors import exit_on_error
from homing.experiment.ablation import ablation
from homing.experiment.inputs import Inputs, stage_parser
from homing.experiment.summary import TrainMetrics
from homing.experiment.train import writing_results
from homing.files import read_json, write_json, write_text


@exit_on_error
def main() -> None:
    parser = stage_parser(__doc__)
    parser.add_argument("--train-metrics", type=Path, required=True)
    parser.add_argument("--out", type=Path, required=True, help="run directories (persisted)")
    parser.add_argument("--metrics", type=Path, required=True)
    parser.add_argument("--report", type=Path, required=True)
    parser.add_argument("--figure", type=Path, required=True)
    args = parser.parse_args()

    inputs = Inputs.from_args(args)
    shortest = read_json(args.train_metrics, "train", TrainMetrics)["shortest_path_steps"]
    result = ablation(inputs, args.out, shortest)

    with writing_results("ablation"):  # a full disk here: the trials are finished and kept
        args.metrics.parent.mkdir(parents=True, exist_ok=True)
        write_json(args.metrics, result)
        ablation_bars(result["variants"], shortest, args.figure)
        write_text(args.report, ablation_markdown(result, args.figure.name))
    for name, t in result["variants"].items():
        print(
            f"ablation[{name}]: {t['converged_trials']}/{t['n_trials']} converged, "
            f"last mean {t['last_mean_steps']:.0f} steps, home {t['home_rate_last']:.0%}"
        )


if __name__ == "__main__":
    main()
