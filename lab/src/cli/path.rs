//! `--path`: a camera path for `vkao render --frames N`, frame 0 at the view's own camera.
//!
//! - `orbit:DEGREES`: each frame turns the eye by DEGREES about the target, around the
//!   camera's up direction;
//! - `dolly:DISTANCE`: each frame moves the eye DISTANCE world units towards the target
//!   (negative: away), the target fixed;
//! - `file:PATH`: one camera per line, `EX,EY,EZ TX,TY,TZ` (eye and target), the up of the
//!   view; frames past the last line hold its camera.
//!
//! A path is parsed without the scene (so a bad one is refused before the scene is read);
//! each frame's camera, with the view's up, is checked by [`CameraPath::cameras`].

use anyhow::{bail, Context as _, Result};
use glam::{DMat3, DVec3};
use vkao::view::Camera;

/// A camera path.
#[derive(Debug, Clone, PartialEq)]
pub enum CameraPath {
    /// Degrees per frame about the target.
    Orbit(f64),
    /// World units per frame towards the target.
    Dolly(f64),
    /// One eye and target per frame.
    Cameras(Vec<(DVec3, DVec3)>),
}

/// A finite number, or an error quoting `s`.
fn finite(s: &str) -> Result<f64> {
    s.trim()
        .parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .with_context(|| format!("takes a finite number, got `{s}`"))
}

/// The eyes and targets of a camera file, one `EX,EY,EZ TX,TY,TZ` per line (blank lines
/// and `#` comments skipped, a UTF-8 byte order mark allowed, as in OBJ files); an error
/// names the line.
fn read_camera_file(path: &str) -> Result<Vec<(DVec3, DVec3)>> {
    let bytes = vkao_lab::input::read_regular(std::path::Path::new(path), 1 << 24)
        .map_err(|e| anyhow::anyhow!("invalid path: cannot read the camera file {path}: {e}"))?;
    let text = String::from_utf8(bytes)
        .with_context(|| format!("invalid path: {path} is not UTF-8 text"))?;
    let text = text.strip_prefix('\u{feff}').unwrap_or(&text);
    let mut cameras = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let camera =
            camera_line(line).with_context(|| format!("invalid path: {path} line {}", i + 1))?;
        cameras.push(camera);
    }
    if cameras.is_empty() {
        bail!("invalid path: {path} holds no camera");
    }
    Ok(cameras)
}

/// The eye and target of one line of a camera file, two distinct points.
fn camera_line(line: &str) -> Result<(DVec3, DVec3)> {
    let vector = |s: &str| -> Result<DVec3> {
        let c: Vec<f64> = s.split(',').map(finite).collect::<Result<_>>()?;
        match c[..] {
            [x, y, z] => Ok(DVec3::new(x, y, z)),
            _ => bail!("expected X,Y,Z, got `{s}`"),
        }
    };
    let parts: Vec<&str> = line.split_whitespace().collect();
    let [eye, target] = parts[..] else {
        bail!("expected `EX,EY,EZ TX,TY,TZ`");
    };
    let (eye, target) = (vector(eye)?, vector(target)?);
    let distance = eye.distance(target);
    if !(distance.is_finite() && distance > 0.0) {
        bail!("eye and target must be two distinct points at a finite distance");
    }
    Ok((eye, target))
}

impl CameraPath {
    /// Parses `--path`, reading a file path as vkao reads every input (regular files only).
    pub fn parse(text: &str) -> Result<CameraPath> {
        let number = |s: &str, what: &str| -> Result<f64> {
            finite(s).map_err(|e| anyhow::anyhow!("invalid path: --path {what} {e}"))
        };
        if let Some(rest) = text.strip_prefix("orbit:") {
            return Ok(CameraPath::Orbit(number(rest, "orbit:DEGREES")?));
        }
        if let Some(rest) = text.strip_prefix("dolly:") {
            return Ok(CameraPath::Dolly(number(rest, "dolly:DISTANCE")?));
        }
        if let Some(path) = text.strip_prefix("file:") {
            return read_camera_file(path).map(CameraPath::Cameras);
        }
        bail!(
            "invalid path: --path must be orbit:DEGREES, dolly:DISTANCE or file:PATH, got `{text}`"
        )
    }

    /// The cameras of frames 0 to `frames - 1` of a path starting at `start`, each checked
    /// (an error names the first frame whose camera cannot be used), before any is rendered.
    pub fn cameras(&self, start: Camera, frames: u32) -> Result<Vec<Camera>> {
        (0..frames)
            .map(|i| {
                let camera = self.camera(start, i);
                camera
                    .validate()
                    .with_context(|| format!("invalid path: frame {i} of {frames}"))?;
                Ok(camera)
            })
            .collect()
    }

    /// The camera of frame `i` of a path starting at `start`.
    pub fn camera(&self, start: Camera, i: u32) -> Camera {
        let steps = f64::from(i);
        match self {
            CameraPath::Orbit(degrees) => {
                let axis = start.up.normalize();
                let turn = DMat3::from_axis_angle(axis, (degrees * steps).to_radians());
                Camera::new(
                    start.target + turn * (start.eye - start.target),
                    start.target,
                    start.up,
                )
            }
            CameraPath::Dolly(distance) => {
                let towards = (start.target - start.eye).normalize();
                Camera::new(
                    start.eye + towards * (distance * steps),
                    start.target,
                    start.up,
                )
            }
            CameraPath::Cameras(cameras) => {
                let last = cameras.len() - 1;
                let (eye, target) = cameras[(i as usize).min(last)];
                Camera::new(eye, target, start.up)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn start() -> Camera {
        Camera::new(DVec3::new(0.0, 1.0, 5.0), DVec3::ZERO, DVec3::Y)
    }

    #[test]
    fn orbits_keep_the_distance_and_dollies_keep_the_direction() {
        let orbit = CameraPath::parse("orbit:90").unwrap();
        assert_eq!(orbit.camera(start(), 0), start());
        let quarter = orbit.camera(start(), 1);
        assert!(
            (quarter.eye - DVec3::new(5.0, 1.0, 0.0)).length() < 1e-12,
            "{quarter:?}"
        );
        let dolly = CameraPath::parse("dolly:0.5").unwrap();
        let closer = dolly.camera(start(), 2);
        let expected = start().eye + (start().target - start().eye).normalize();
        assert!((closer.eye - expected).length() < 1e-12);
        assert!(CameraPath::parse("spin:3").is_err());
        assert!(CameraPath::parse("orbit:nan").is_err());
    }

    #[test]
    fn camera_files_hold_their_last_camera() {
        let dir = std::env::temp_dir().join(format!("vkao-path-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("cameras.txt");
        std::fs::write(&file, "# eye target\n0,1,5 0,0,0\n1,1,5 0,0,0\n").unwrap();
        let path = CameraPath::parse(&format!("file:{}", file.display())).unwrap();
        assert_eq!(path.camera(start(), 1).eye, DVec3::new(1.0, 1.0, 5.0));
        assert_eq!(path.camera(start(), 7).eye, DVec3::new(1.0, 1.0, 5.0));
        let error = |text: &str| {
            std::fs::write(&file, text).unwrap();
            let error = CameraPath::parse(&format!("file:{}", file.display())).unwrap_err();
            format!("{error:#}")
        };
        let name = file.display();
        assert_eq!(
            error("0,1,5\n"),
            format!("invalid path: {name} line 1: expected `EX,EY,EZ TX,TY,TZ`")
        );
        // Every error names its line: a bad number, a short vector, an unusable camera.
        assert_eq!(
            error("# c\n\n0,1,5 0,x,0\n"),
            format!("invalid path: {name} line 3: takes a finite number, got `x`")
        );
        assert_eq!(
            error("0,1,5 0,0,0\n0,1 0,0,0\n"),
            format!("invalid path: {name} line 2: expected X,Y,Z, got `0,1`")
        );
        assert!(error("1,1,1 1,1,1\n").starts_with(&format!("invalid path: {name} line 1: ")));
        // A byte order mark before the first line is no part of it.
        std::fs::write(&file, "\u{feff}# eye target\n0,1,5 0,0,0\n").unwrap();
        let path = CameraPath::parse(&format!("file:{}", file.display())).unwrap();
        assert_eq!(
            path,
            CameraPath::Cameras(vec![(DVec3::new(0.0, 1.0, 5.0), DVec3::ZERO)])
        );
        let _ = std::fs::remove_dir_all(&dir);
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig {
            cases: 64,
            ..proptest::prelude::ProptestConfig::default()
        })]

        /// Any text in a camera file is cameras that pass their checks or one line naming
        /// what is wrong, never a panic.
        #[test]
        fn any_camera_file_is_checked_cameras_or_one_error_line(
            chars in proptest::collection::vec(
                proptest::sample::select("0123456789.,-+eE# \n\r\tinfa\u{feff}x".chars().collect::<Vec<_>>()),
                0..120,
            ),
        ) {
            let dir = std::env::temp_dir().join(format!("vkao-path-fuzz-{}", std::process::id()));
            std::fs::create_dir_all(&dir).unwrap();
            let file = dir.join("cameras.txt");
            std::fs::write(&file, chars.iter().collect::<String>()).unwrap();
            match CameraPath::parse(&format!("file:{}", file.display())) {
                Ok(path @ CameraPath::Cameras(_)) => {
                    // Every frame's camera passes its checks, or the frame is named.
                    let named = |e: anyhow::Error| format!("{e:#}").starts_with("invalid path: frame ");
                    let frames = path.cameras(start(), 8);
                    proptest::prop_assert!(frames.map_or_else(named, |c| c.len() == 8));
                }
                Ok(other) => proptest::prop_assert!(false, "a file gave {other:?}"),
                Err(e) => proptest::prop_assert!(!format!("{e:#}").contains('\n'), "{e:#}"),
            }
        }
    }
}
