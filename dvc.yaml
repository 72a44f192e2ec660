# The pipeline of the paper's experiment (section V). `dvc repro` runs it; `dvc exp run -S ...`
# compares variants. Each stage is one thin script in pipeline/ and one section of params.yaml.
stages:
  snapshots:
    cmd: python pipeline/snapshots.py --params params.yaml --out data/snapshots
    deps:
      - pipeline/snapshots.py
      - homing/actions.py
      - homing/params.py
      - homing/experiment/config.py
      - homing/sim
    params:
      - world
      - snapshots
    outs:
      - data/snapshots

  calibrate:
    cmd: >-
      python pipeline/calibrate.py --params params.yaml --snapshots data/snapshots
      --out data/calibration
    deps:
      - pipeline/calibrate.py
      - homing/actions.py
      - homing/params.py
      - homing/experiment/config.py
      - homing/experiment/calibrate.py
      - homing/analysis/calibration_figures.py
      - homing/sim
      - homing/vision
      - data/snapshots
    params:
      - world
      - features
      - calibrate
    outs:
      - data/calibration/jdm_map.npz
      - data/calibration/fig1_rotation.png
      - data/calibration/jdm_map.png
    metrics:
      - data/calibration/thresholds.json:
          cache: false

  train:
    cmd: >-
      python pipeline/train.py --params params.yaml --snapshots data/snapshots
      --thresholds data/calibration/thresholds.json --out data/train
      --metrics data/metrics/train.json --plots data/plots/train.tsv
    deps:
      - pipeline/train.py
      - homing/actions.py
      - homing/params.py
      - homing/experiment
      - homing/sim
      - homing/vision
      - homing/learner
      - homing/records
      - data/snapshots
      - data/calibration/thresholds.json
    params:
      - world
      - features
      - actions
      - agent
      - reward
      - termination
      - starts
      - paper
      - train
    outs:
      - data/train:
          persist: true            # a killed run resumes from its last finished episode
          push: false              # GBs of MCAP logs stay in the local cache
    metrics:
      - data/metrics/train.json:
          cache: false
    plots:
      - data/plots/train.tsv:
          cache: false
          x: episode

  heldout:                         # the yardstick: no training setting reaches it
    cmd: >-
      python pipeline/heldout.py --params params.yaml --snapshots data/snapshots
      --out data/heldout/yardstick.json
    deps:
      - pipeline/heldout.py
      - homing/actions.py
      - homing/params.py
      - homing/experiment/config.py
      - homing/experiment/heldout.py
      - homing/records/meta.py
      - homing/sim
      - data/snapshots
    params:
      - world
      - heldout
    outs:
      - data/heldout/yardstick.json:
          cache: false             # in git: every run is measured from these starts

  evaluate:
    cmd: >-
      python pipeline/evaluate.py --params params.yaml --snapshots data/snapshots
      --thresholds data/calibration/thresholds.json --heldout data/heldout/yardstick.json
      --train data/train --out data/evaluate --metrics data/metrics/evaluate.json
    deps:
      - pipeline/evaluate.py
      - homing/actions.py
      - homing/params.py
      - homing/experiment
      - homing/sim
      - homing/vision
      - homing/learner
      - homing/records
      - data/snapshots
      - data/calibration/thresholds.json
      - data/heldout/yardstick.json
      - data/train
    params:
      - world
      - features
      - actions
      - agent
      - reward
      - termination
      - starts
      - paper
      - train
      - heldout
      - evaluate
    outs:
      - data/evaluate:
          push: false
    metrics:
      - data/metrics/evaluate.json:
          cache: false

  study:                           # variants x seeds x episodes of study.design, ranked
    cmd: >-
      python pipeline/study.py --params params.yaml --snapshots data/snapshots
      --thresholds data/calibration/thresholds.json --heldout data/heldout/yardstick.json
      --out data/study --metrics data/metrics/study.json --report data/study.md
      --figure data/study.png
    deps:
      - pipeline/study.py
      - homing/actions.py
      - homing/params.py
      - homing/experiment
      - homing/analysis/figures.py
      - homing/analysis/report.py
      - homing/sim
      - homing/vision
      - homing/learner
      - homing/records
      - data/snapshots
      - data/calibration/thresholds.json
      - data/heldout/yardstick.json
    params:
      - world
      - features
      - actions
      - agent
      - reward
      - termination
      - starts
      - paper
      - study
      - train.episodes
      - heldout
      - evaluate
    outs:
      - data/study:
          persist: true            # a killed run resumes from its trials' last episodes
          push: false
      - data/study.md:
          cache: false
      - data/study.png:
          cache: false
    metrics:
      - data/metrics/study.json:
          cache: false

  baselines:                       # policies that do not learn, and deep RL, on the same yardstick
    cmd: >-
      python pipeline/baselines.py --params params.yaml --snapshots data/snapshots
      --thresholds data/calibration/thresholds.json --heldout data/heldout/yardstick.json
      --out data/baselines --metrics data/metrics/baselines.json
    deps:
      - pipeline/baselines.py
      - homing/actions.py
      - homing/params.py
      - homing/baselines
      - homing/experiment
      - homing/sim
      - homing/vision
      - data/snapshots
      - data/calibration/thresholds.json
      - data/heldout/yardstick.json
    params:
      - world
      - actions                      # the deep baselines act with ours' set
      - features                     # not agent: no baseline asks ours' learner (tests/test_baselines.py)
      - reward
      - termination
      - starts
      - paper
      - train.config
      - train.max_episode_steps      # the deep baselines train with the train stage's step limit
      - study.design                 # their saves run from the study's held-out subset
      - study.designs
      - heldout
      - evaluate
      - baselines
    outs:
      - data/baselines:
          push: false
    metrics:
      - data/metrics/baselines.json:
          cache: false

  analyze:
    cmd: >-
      python pipeline/analyze.py --params params.yaml --data data --figures data/figures
      --report data/report.md --pooled data/metrics/pooled.json
    deps:
      - pipeline/analyze.py
      - homing/actions.py
      - homing/params.py
      - homing/analysis
      - homing/experiment
      - homing/records
      - data/snapshots
      - data/calibration
      - data/heldout/yardstick.json
      - data/train
      - data/evaluate
      - data/metrics/train.json
      - data/metrics/evaluate.json
      - data/metrics/baselines.json
      - data/metrics/study.json
    params:
      - world
      - calibrate
      - actions
      - agent
      - reward
      - termination
      - starts
      - paper
      - train
      - heldout
      - evaluate
      - analyze
    outs:
      - data/figures:
          cache: false             # small PNGs in git, so the report reads on a fresh clone
      - data/report.md:
          cache: false
    metrics:
      - data/metrics/pooled.json:
          cache: false

plots:
  - steps per episode (mean of trials):
      x: episode
      y:
        data/plots/train.tsv: [steps_mean]
      y_label: steps
  - return per episode (mean of trials):
      x: episode
      y:
        data/plots/train.tsv: [return_mean]
      y_label: return
  - exploration:
      x: episode
      y:
        data/plots/train.tsv: [epsilon_mean, explore_share_mean]
  - learning rate:
      x: episode
      y:
        data/plots/train.tsv: [alpha_mean]
  - data/figures/fig5_learning.png
  - data/figures/fig6_routes.png
