# CI check: AMCL with 6000 particles finds a TurtleBot3 in the paper's four similar rooms,
# on the world's exact grid, over 4 seeds. Copy and edit: `semloc scenario check FILE`.
schema_version: 1
name: paper-amcl-global-localization
generate: {template: paper, seed: 1}
start: random
controller: {type: wander}
duration_s: 240
seed: 11
expect:
  localize: {method: amcl, particles: 6000, map: rasterized}
  seeds: 4
  localized_within_s: 240
  final_error_max_m: 0.5
  min_success_rate: 0.25
