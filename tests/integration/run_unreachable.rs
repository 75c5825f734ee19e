//! `reorient run` on a valid target out of the planner's reach (issue 16, "Bad input"):
//! exit 1 with the reason and the nearest reachable target, in words and in `--json`, and
//! that offered target, run in its turn, is reached.
//!
//! The target, 33, 28 mm at 25° from the default start (27.94, 27.94 mm, 0°), was found by
//! hand with `reorient reach --from 27.94,27.94,0 --angle 25`: at 25° the map's reachable
//! centres span x ≈ 25.4–30.4 mm on the start's row, so a centre 5 mm along +x is out of
//! reach (the +x end has under 2 mm of axial room at that angle: docs/planning.md).

use super::common::{number, reorient};

const TARGET: [f64; 3] = [33.0, 28.0, 25.0];

fn target_flag() -> String {
    format!("{},{},{}", TARGET[0], TARGET[1], TARGET[2])
}

#[test]
fn an_unreachable_target_exits_1_with_the_reason_and_a_nearest_target_that_is_reached() {
    let target = target_flag();
    let out = reorient(&["run", "--headless", "--json", "--target", target.as_str()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    let doc: serde_json::Value =
        serde_json::from_slice(&out.stdout).expect("stdout is exactly one JSON document");
    assert_eq!(doc["reached"], false);
    assert_eq!(doc["stop_reason"]["reason"], "no_plan", "{doc}");
    assert_eq!(doc["pushes"], 0);
    assert!(stderr.contains("unreachable: no plan"), "{stderr}");
    let nearest = &doc["nearest_reachable"];
    let (x, y, deg) = (
        number(nearest, "x_mm"),
        number(nearest, "y_mm"),
        number(nearest, "angle_deg"),
    );
    let pushes = nearest["pushes"].as_u64().expect("pushes is a count");
    assert!((1..=3).contains(&pushes), "{nearest}");
    // Within the search's 10 mm of the start and 5° of the target's angle, and not the
    // target itself.
    assert!((x - 27.94).abs() <= 10.0 + 1e-9 && (y - 27.94).abs() <= 10.0 + 1e-9);
    assert!((deg - TARGET[2]).abs() <= 5.0 + 1e-9, "{nearest}");
    assert!((x - TARGET[0]).hypot(y - TARGET[1]) > 0.25 || (deg - TARGET[2]).abs() > 0.5);
    let offered = format!("{x},{y},{deg}");
    println!("{target}: exit 1, offered {offered} ({pushes} pushes)");
    assert!(
        stderr.contains(&format!(
            "nearest reachable target: {x:.3},{y:.3},{deg:.3} ({pushes} pushes)"
        )),
        "{stderr}"
    );

    // The text summary says the same (the reason on stdout, the offer on stderr).
    let text = reorient(&["run", "--headless", "--target", target.as_str()]);
    let (stdout, stderr) = (
        String::from_utf8_lossy(&text.stdout),
        String::from_utf8_lossy(&text.stderr),
    );
    assert_eq!(text.status.code(), Some(1), "{stderr}");
    assert!(stdout.contains("no plan: no multi-push plan"), "{stdout}");
    assert!(
        stderr.contains(&format!("nearest reachable target: {x:.3},{y:.3},{deg:.3}")),
        "{stderr}"
    );

    // The real check: the offered target is reached (within 1 mm and 1°) on the same
    // tactile simulation.
    let run = reorient(&["run", "--headless", "--json", "--target", offered.as_str()]);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(0), "{offered}: {stderr}");
    let doc: serde_json::Value = serde_json::from_slice(&run.stdout).expect("one JSON document");
    assert_eq!(doc["reached"], true, "{doc}");
    assert!(doc.get("nearest_reachable").is_none(), "{doc}");
    let e = &doc["final_error"];
    assert!(number(e, "x_mm").hypot(number(e, "y_mm")) <= 1.0, "{e}");
    assert!(number(e, "angle_deg").abs() <= 1.0, "{e}");
}
