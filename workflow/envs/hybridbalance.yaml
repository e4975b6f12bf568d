# Software of every rule (only used with --software-deployment-method conda; the default
# route is the hash-pinned virtualenv of the README, built from environment.lock).
channels:
  - conda-forge
dependencies:
  - python=3.11
  - pip
  - pip:
      - -e ../..
