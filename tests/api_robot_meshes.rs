//! `GET /v1/robots/{id}/meshes`: the link meshes simplified for display.

mod common;

use common::spawn_app;
use std::collections::HashSet;

#[tokio::test]
async fn robot_meshes_cover_the_links_with_meshes_with_indices_in_range() {
    let app = spawn_app().await;
    let robot = app.get("/v1/robots/yumi-inspire").await.json();
    let with_mesh: Vec<&str> = robot["geometry"]["links"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|l| l.get("mesh").is_some())
        .map(|l| l["name"].as_str().unwrap())
        .collect();
    assert!(with_mesh.len() >= 20, "links with meshes: {with_mesh:?}");

    let r = app.get("/v1/robots/yumi-inspire/meshes").await;
    assert_eq!(r.status, 200);
    assert_eq!(r.header("content-type"), Some("application/json"));
    let doc = r.json();
    assert_eq!(doc["robot"], "yumi-inspire");
    let cell = doc["cell"].as_f64().unwrap();
    assert!(cell > 0.0 && cell <= 0.01, "cell {cell}");
    let links = doc["links"].as_array().unwrap();
    let names: Vec<&str> = links.iter().map(|l| l["link"].as_str().unwrap()).collect();
    assert_eq!(
        names, with_mesh,
        "one display mesh per link with a mesh, in link order"
    );

    let (mut before, mut after) = (0, 0);
    for l in links {
        let name = l["link"].as_str().unwrap();
        let v = l["vertices"].as_array().unwrap();
        let t = l["triangles"].as_array().unwrap();
        assert!(
            !t.is_empty() && v.len() % 3 == 0 && t.len() % 3 == 0,
            "{name}"
        );
        let n = (v.len() / 3) as u64;
        let mut used = HashSet::new();
        for tri in t.chunks(3) {
            let ijk: Vec<u64> = tri.iter().map(|i| i.as_u64().unwrap()).collect();
            assert!(
                ijk.iter().all(|&i| i < n),
                "{name}: {ijk:?} beyond {n} vertices"
            );
            assert!(
                ijk[0] != ijk[1] && ijk[1] != ijk[2] && ijk[0] != ijk[2],
                "{name}: degenerate {ijk:?}"
            );
            used.extend(ijk);
        }
        assert_eq!(used.len() as u64, n, "{name}: every vertex is used");
        // Link-frame coordinates, rounded to 0.1 mm: no link is a metre across.
        for x in v {
            let x = x.as_f64().unwrap();
            assert!(x.abs() < 1.0, "{name}: {x}");
            assert!(((x * 1e4).round() - x * 1e4).abs() < 1e-6, "{name}: {x}");
        }
        let source = l["source_triangles"].as_u64().unwrap();
        assert!((t.len() / 3) as u64 <= source, "{name}");
        before += source;
        after += (t.len() / 3) as u64;
    }
    assert!(
        after * 3 < before,
        "{before} triangles simplified to {after}"
    );
    assert!(
        r.text.len() < 1_500_000,
        "{} bytes of JSON for the built-in robot",
        r.text.len()
    );
    eprintln!(
        "display meshes: {before} triangles -> {after}, {} bytes",
        r.text.len()
    );

    // Cached: the second answer is the same document.
    let again = app.get("/v1/robots/yumi-inspire/meshes").await;
    assert_eq!(again.text, r.text);
    app.get("/v1/robots/r2d2/meshes").await.problem(404);
}
