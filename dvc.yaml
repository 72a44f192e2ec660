stages:
  snapshots:
    cmd: python pipeline/snapshots.py --params params.yaml --out data/snapshots
    deps:
      - pipeline/snapshots.py
      - homing/sim
    params:
      - world
      - snapshots
    outs:
      - data/snapshots
