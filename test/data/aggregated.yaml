# Parameters of the replay that made aggregated_expected/ (test/data/make_bags.py):
#   pac2002-replay test/data/aggregated OUT --params-file test/data/aggregated.yaml
/**:
  ros__parameters:
    input_layout: "aggregated"
    diagnostics_period: 0.25
