"""Stage `analyze`: the paper's figures (Fig. 1, 5, 6) and data/report.md, from logs and metrics."""

import argparse
from pathlib import Path

from homing.errors import exit_on_error
from homing.experiment.analyze import analyze
from homing.experiment.config import Params
from homing.files import write_json, write_text
from homing.params import read_params
from homing.records.meta import params_hash


@exit_on_error
def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--params", type=Path, required=True)
    parser.add_argument("--data", type=Path, required=True, help="the other stages' outputs")
    parser.add_argument("--figures", type=Path, required=True)
    parser.add_argument("--report", type=Path, required=True)
    parser.add_argument("--pooled", type=Path, required=True, help="analyze.pooled's figures")
    args = parser.parse_args()

    params = Params.load(args.params)
    result = analyze(params, params_hash(read_params(args.params)), args.data, args.figures)
    write_text(args.report, result.report)
    write_json(args.pooled, result.pooled)
    print(f"analyze: figures in {args.figures}, report in {args.report}")


if __name__ == "__main__":
    main()
