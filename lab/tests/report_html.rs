//! `report.html` opened in a real browser (Debian's chromium, headless): it renders without
//! a console message or script error, its self-test passes (each slider moves its overlay,
//! each toggle swaps to the error map and back, every image and chart has a box), a slider
//! moved changes the pixels shown, and every chart area holds pixels other than the page's
//! background.
//!
//! Ignored by a plain `cargo test` (it needs chromium); CI installs chromium and runs it with
//! `cargo test -p vkao-lab --test report_html -- --ignored`, where a missing browser fails.

use std::path::{Path, PathBuf};
use std::process::Command;

const WINDOW: (u32, u32) = (1280, 2400);

fn temp_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("vkao-html-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs headless chromium on `page` (a file URL with its fragment) with `args`; returns
/// its stdout and stderr.
fn chromium(profile: &Path, page: &str, args: &[&str]) -> (String, String) {
    let output = Command::new("chromium")
        .args([
            "--headless=new",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--hide-scrollbars",
            "--enable-logging=stderr",
            "--v=0",
            "--virtual-time-budget=5000",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg(format!("--window-size={},{}", WINDOW.0, WINDOW.1))
        .args(args)
        .arg(page)
        .output()
        .expect("chromium runs (install Debian's chromium package)");
    assert!(output.status.success(), "{output:?}");
    (
        String::from_utf8_lossy(&output.stdout).into_owned(),
        String::from_utf8_lossy(&output.stderr).into_owned(),
    )
}

/// The value of attribute `name` of the element with id `id` in `dom`.
fn attribute<'a>(dom: &'a str, id: &str, name: &str) -> &'a str {
    let at = dom
        .find(&format!("id=\"{id}\""))
        .expect("the element is there");
    let tag_end = at + dom[at..].find('>').unwrap();
    let tag = &dom[..tag_end];
    let start = tag.rfind('<').unwrap();
    let tag = &dom[start..tag_end];
    let key = format!("{name}=\"");
    let from = tag.find(&key).unwrap_or_else(|| panic!("{name} in {tag}")) + key.len();
    let to = from + tag[from..].find('"').unwrap();
    &tag[from..to]
}

fn screenshot(profile: &Path, page: &str, file: &Path) -> image::RgbImage {
    let shot = format!("--screenshot={}", file.display());
    let (_, stderr) = chromium(profile, page, &[&shot]);
    assert!(file.is_file(), "{stderr}");
    image::open(file).unwrap().to_rgb8()
}

#[test]
#[ignore = "needs chromium: CI runs it with -- --ignored"]
fn the_report_renders_in_a_browser_and_its_sliders_and_toggles_work() {
    let dir = temp_dir("report");
    let out = dir.join("out");
    let output = Command::new(env!("CARGO_BIN_EXE_vkao"))
        .args([
            "render",
            "--scene",
            "builtin:boxes",
            "--width",
            "96",
            "--height",
            "54",
            "--method",
            "hbao,gtao",
            "--reference",
            "--spp",
            "16",
            "--no-cache",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(output.status.success(), "{output:?}");
    let page = format!("file://{}", out.join("report.html").display());
    let profile = dir.join("profile");

    // Loaded with its self-test: no console message, and every check passes.
    let (dom, stderr) = chromium(&profile, &format!("{page}#selftest"), &["--dump-dom"]);
    let console: Vec<&str> = stderr.lines().filter(|l| l.contains(":CONSOLE")).collect();
    assert!(console.is_empty(), "{console:#?}");
    assert_eq!(attribute(&dom, "selftest", "data-status"), "pass", "{dom}");
    for method in ["hbao", "gtao"] {
        assert!(dom.contains(&format!("slider {method} moves")), "{dom}");
        assert!(dom.contains(&format!("toggle {method} swaps")), "{dom}");
    }
    let charts: Vec<[f64; 4]> =
        serde_json::from_str(&attribute(&dom, "selftest", "data-charts").replace("&quot;", "\""))
            .unwrap();
    assert!(!charts.is_empty(), "{dom}");

    // The sliders at 5% and at 95%: the pixels shown change where the images are.
    let left = screenshot(&profile, &format!("{page}#slider=5"), &dir.join("left.png"));
    let right = screenshot(
        &profile,
        &format!("{page}#slider=95"),
        &dir.join("right.png"),
    );
    assert_eq!(left.dimensions(), right.dimensions());
    let changed = left
        .pixels()
        .zip(right.pixels())
        .filter(|(a, b)| a != b)
        .count();
    assert!(changed > 500, "{changed} pixels changed");

    // Every chart area holds pixels other than the page's white.
    for [x, y, w, h] in charts {
        let (x0, y0) = (x.max(0.0) as u32, y.max(0.0) as u32);
        let (x1, y1) = (
            ((x + w) as u32).min(left.width()),
            ((y + h) as u32).min(left.height()),
        );
        assert!(
            x1 > x0 && y1 > y0,
            "the chart at {x},{y} is on the screenshot"
        );
        let inked = (y0..y1)
            .flat_map(|y| (x0..x1).map(move |x| (x, y)))
            .filter(|&(x, y)| left.get_pixel(x, y).0 != [255, 255, 255])
            .count();
        assert!(
            inked > 50,
            "the chart at {x},{y} is blank ({inked} pixels drawn)"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
