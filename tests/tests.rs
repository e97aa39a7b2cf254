//! End-to-end tests of the `egolab` binary and checks against independent references
//! (shapely, jsonschema) installed into a pinned venv under `target/`.

mod support;

mod av2_oracle;
mod check;
mod cli_datasets;
mod cli_eval;
mod cli_run;
mod cli_shard;
mod cli_starpoly;
mod cli_study;
mod commonroad_import;
mod commonroad_oracle;
mod golden;
mod hostile_input;
mod iou_oracle;
mod metric_behaviour;
mod metrics_oracle;
mod nuscenes_oracle;
mod out_paths;
mod recording;
mod scenario_library;
mod schema;
mod tidy;
mod waymo_oracle;
