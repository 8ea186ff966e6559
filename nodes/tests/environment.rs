//! The environmental nodes through the engine.

use std::path::Path;
use std::sync::Arc;

use heliform_graph::{Evaluator, FilePolicy, Graph, GraphFile, Request, Session, Status};
use serde_json::json;

#[test]
fn an_unshaded_horizontal_shell_receives_the_weather_files_global_horizontal_sum() {
    // A flat 20 x 20 m "shell" facing up sees the whole sky: its annual irradiation is the EPW's
    // global horizontal sum, 1435.9 kWh/m2 (examples/weather/README.md). The patch-spread direct
    // component moves the sun to patch centres (Ladybug's sky-matrix method is 1.2-1.8 % low).
    for (sky, direct, tolerance) in [("tregenza", "patches", 0.01), ("reinhart", "sun", 0.005)] {
        let doc = json!({ "heliform": 1, "nodes": {
            "f": { "type": "Footprint", "params": { "rectangle": { "span": 20, "length": 20 } } },
            "t": { "type": "Topology", "params": { "edge_length_m": 5 } },
            "w": { "type": "Weather", "params": { "path": "weather/tmy_45.000_8.000_2005_2023.epw", "timestamps": "utc" } },
            "r": { "type": "Radiation", "params": { "sky": sky, "direct": direct, "grid_m": 5.0, "height_m": -1.0 } } },
            "links": [["f.footprint", "t.footprint"], ["t.mesh", "r.mesh"], ["w.weather", "r.weather"]] });
        let session = Session::new(
            Arc::new(heliform_nodes::registry()),
            FilePolicy::new(Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples")),
        );
        let graph = Graph::from_file(
            &GraphFile::parse(&doc.to_string()).unwrap(),
            &session.registry,
        )
        .unwrap();
        let e = Evaluator::new().evaluate(&graph, &Request::All, &session);
        let r = e.node("r").unwrap();
        assert_eq!(r.status, Status::Computed, "{:?}", r.error);
        let on = e.output("r.on_shell_kwh_m2").unwrap().as_number().unwrap();
        assert!(
            (on / 1435.9 - 1.0).abs() < tolerance,
            "{sky} {direct}: {on}"
        );
        // Under a roof at ground level a grid 1 m below sees nothing but the sides.
        assert!(
            e.output("r.below_shell_kwh_m2")
                .unwrap()
                .as_number()
                .unwrap()
                < on
        );
    }
}
