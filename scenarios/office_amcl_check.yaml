# CI check: an office building whose room layouts all differ (similarity 0). The shells are
# still identical and a 3.5 m lidar sees only walls and furniture legs, so even here AMCL with
# nav2 defaults localizes in only part of the trials: the expectation says so.
# Copy and edit: `semloc scenario check FILE`.
schema_version: 1
name: office-distinct-layouts
generate: {template: office, rooms: 6, similarity: 0.0, seed: 2}
start: random
controller: {type: wander}
duration_s: 400
seed: 3
expect:
  localize: {method: amcl, particles: 20000, map: rasterized}
  seeds: 3
  localized_within_s: 400
  final_error_max_m: 0.5
  min_success_rate: 0.33
