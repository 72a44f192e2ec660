"""Stage `train`: the paper's experiment (section V), trials x episodes, every step logged."""

from pathlib import Path

from homing.errors import exit_on_error
from homing.experiment.inputs import Inputs, stage_parser
from homing.experiment.train import train, write_tsv, writing_results
from homing.files import write_json


@exit_on_error
def main() -> None:
    parser = stage_parser(__doc__)
    parser.add_argument("--out", type=Path, required=True, help="run directory (persisted)")
    parser.add_argument("--metrics", type=Path, required=True)
    parser.add_argument("--plots", type=Path, required=True)
    args = parser.parse_args()

    inputs = Inputs.from_args(args)  # before any output
    result = train(inputs, args.out)

    m = result.metrics
    with writing_results("train"):  # a full disk here: the trials are finished and kept
        args.metrics.parent.mkdir(parents=True, exist_ok=True)
        write_json(args.metrics, m)
        args.plots.parent.mkdir(parents=True, exist_ok=True)
        write_tsv(args.plots, result.curves)
    print(
        f"train[{m['config']}]: {m['converged_trials']}/{m['n_trials']} trials converged, "
        f"last-50 mean {m['last_mean_steps']:.0f} steps "
        f"({m['last_mean_over_shortest']:.2f}x the shortest path of {m['shortest_path_steps']})"
    )


if __name__ == "__main__":
    main()
