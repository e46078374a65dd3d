//! Robots: the list and one robot with joints, limits and geometry.

mod common;

use common::spawn_app;

#[tokio::test]
async fn robots_list_and_get_with_geometry() {
    let app = spawn_app().await;
    let list = app.get("/v1/robots").await;
    assert_eq!(list.status, 200);
    let list = list.json();
    let ids: Vec<&str> = list["items"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["id"].as_str().unwrap())
        .collect();
    assert!(ids.contains(&"yumi-inspire"), "{list}");
    assert!(
        list["items"][0].get("geometry").is_none(),
        "the list has no geometry"
    );

    let r = app.get("/v1/robots/yumi-inspire").await;
    assert_eq!(r.status, 200);
    let robot = r.json();
    assert_eq!(robot["dof"], 26);
    let joints = robot["joints"].as_array().unwrap();
    assert_eq!(joints.len(), 26);
    for j in joints {
        assert!(
            j["lower"].as_f64().unwrap() < j["upper"].as_f64().unwrap(),
            "{j}"
        );
        assert!(j["velocity"].as_f64().unwrap() > 0.0);
    }
    let links = robot["geometry"]["links"].as_array().unwrap();
    assert!(
        links
            .iter()
            .any(|l| !l["shapes"].as_array().unwrap().is_empty()),
        "links carry shapes"
    );
    app.get("/v1/robots/r2d2").await.problem(404);
}
