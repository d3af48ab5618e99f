# The lab the LabGuard-Bench corpus (bench/data/corpus.jsonl) assumes: the zones its rules
# name. Boxes are nominal (world frame, m); only the names matter for grounding:
#   labguard eval grounding --grounder hybrid --lab grounding/data/corpus_lab.yaml
zone_boxes:
  operator_zone: {min: [0.5, -0.5, 0.0], max: [1.0, 0.5, 2.0]}
  exit_path: {min: [-1.5, 1.0, 0.0], max: [-1.0, 1.5, 2.2]}
  fume_hood: {min: [-0.9, -0.5, 0.8], max: [-0.3, 0.5, 1.6]}
  sink_area: {min: [0.0, 0.8, 0.7], max: [0.4, 1.2, 1.2]}
  hotplate_area: {min: [-0.2, -0.3, 0.8], max: [0.1, 0.0, 1.1]}
  balance_enclosure: {min: [0.2, -0.4, 0.8], max: [0.4, -0.2, 1.1]}
