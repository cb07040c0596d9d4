//! `vkao bench --set`: the methods measured over a set of scenes, so that defaults are chosen
//! over many scenes and never one. Per scene: every method at the medium preset with each
//! denoise and with none, at its limit count, at half resolution and settled under temporal
//! accumulation; gtao's limit at several slab thicknesses; the march over the same depth
//! buffer at the same thicknesses; the reference at two seeds for its own noise; and each
//! method's error taken apart ([`Decomposition`]).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::bench::{BenchConfig, BenchRow};
use crate::input::read_regular;
use crate::report::metrics::{compare_masked, ErrorStats};
use vkao::error::{Error, Result};
use vkao::settings::denoise::Denoise;
use vkao::settings::method::{Method, SampleCount};
use vkao::settings::normals::NormalSource;
use vkao::settings::preset::{HorizonSteps, Preset, Quality};
use vkao::settings::resolution::Resolution;
use vkao::settings::MAX_SAMPLES;

/// The slab thicknesses (fractions of R; `None` infinite) gtao's limit and the march are
/// measured at.
pub const THICKNESSES: [Option<f64>; 5] = [Some(0.25), Some(0.5), Some(1.0), Some(2.0), None];

/// A method's limit count: where more sampling changes nothing (32 x 32 for the horizon
/// methods, the most samples for the sampling ones).
pub fn limit_count(method: Method) -> SampleCount {
    match method.preset_count(Preset::Medium) {
        SampleCount::Samples(_) => SampleCount::Samples(MAX_SAMPLES),
        SampleCount::Horizons(_) => SampleCount::Horizons(HorizonSteps::new(32, 32)),
    }
}

/// Frames of accumulation before a temporal row is measured: twice the window of 16.
pub const TEMPORAL_SETTLE_FRAMES: u32 = 32;

/// The largest set manifest read, and the most scenes it may name.
const MAX_MANIFEST_BYTES: u64 = 1 << 20;
const MAX_SCENES: usize = 64;

/// A set of scenes, each with its camera and radius: a manifest file, or a built-in set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SceneSet {
    /// The set's name.
    pub name: String,
    /// Its scenes, in order.
    pub scenes: Vec<SetScene>,
}

/// One scene of a set. A field left out takes the scene's own (its file's camera, or the
/// framing view; a built-in scene's view).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SetScene {
    /// A short name for tables: letters, digits, `-` and `_`.
    pub name: String,
    /// `builtin:NAME`, or a scene file relative to the manifest's folder.
    pub scene: String,
    /// Camera position.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub eye: Option<[f64; 3]>,
    /// The point the camera looks at.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target: Option<[f64; 3]>,
    /// Full vertical field of view in degrees.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fov_y: Option<f64>,
    /// Near plane distance.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub near: Option<f64>,
    /// Occlusion radius in world units.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// What the scene has that a method may find hard (`overhang`, `thin`), for the tables.
    #[serde(default)]
    pub features: Vec<String>,
}

impl SceneSet {
    /// The built-in sets: `builtin`, the built-in scenes with modelled content (courtyard,
    /// boxes, house, arcade) at their own views.
    pub fn builtin(name: &str) -> Option<SceneSet> {
        let scene = |name: &str, features: &[&str]| SetScene {
            name: name.to_string(),
            scene: format!("builtin:{name}"),
            eye: None,
            target: None,
            fov_y: None,
            near: None,
            radius: None,
            features: features.iter().map(|f| f.to_string()).collect(),
        };
        (name == "builtin").then(|| SceneSet {
            name: name.to_string(),
            scenes: vec![
                scene("courtyard", &["thin"]),
                scene("boxes", &[]),
                scene("house", &["overhang", "thin"]),
                scene("arcade", &["overhang", "thin"]),
            ],
        })
    }

    /// A built-in set by name, or the manifest at `spec` (JSON, as [`SceneSet`] reads),
    /// its scene files made relative to its folder. Unless `files_anywhere`, each scene file
    /// must be a relative path that stays inside that folder (no `..`), as a glTF file's
    /// buffers must.
    pub fn load(spec: &str, files_anywhere: bool) -> Result<SceneSet> {
        if let Some(set) = SceneSet::builtin(spec) {
            return Ok(set);
        }
        let path = Path::new(spec);
        let refuse = |message: String| Error::invalid("set", message);
        let bytes = read_regular(path, MAX_MANIFEST_BYTES).map_err(|e| {
            refuse(format!(
                "--set {spec}: not `builtin` nor a readable manifest: {e}"
            ))
        })?;
        let mut set: SceneSet = serde_json::from_slice(&bytes)
            .map_err(|e| refuse(format!("--set {spec}: not a scene set manifest: {e}")))?;
        set.check(files_anywhere)
            .map_err(|m| refuse(format!("--set {spec}: {m}")))?;
        let folder = path.parent().unwrap_or(Path::new("."));
        for scene in &mut set.scenes {
            if !scene.scene.starts_with("builtin:") {
                let file: PathBuf = folder.join(&scene.scene);
                scene.scene = file.to_string_lossy().into_owned();
            }
        }
        Ok(set)
    }

    /// What a manifest must be: a plain name, 1 to 64 scenes of distinct plain names and
    /// features (they go into tables as they are), scene files inside its folder unless
    /// `files_anywhere`.
    fn check(&self, files_anywhere: bool) -> std::result::Result<(), String> {
        let shown = |text: &str| text.chars().take(60).collect::<String>();
        if !is_plain(&self.name) {
            return Err(format!(
                "the set's name {:?} is not 1 to 40 letters, digits, - or _",
                shown(&self.name)
            ));
        }
        if self.scenes.is_empty() || self.scenes.len() > MAX_SCENES {
            return Err(format!(
                "a set holds 1 to {MAX_SCENES} scenes, this one {}",
                self.scenes.len()
            ));
        }
        for (i, scene) in self.scenes.iter().enumerate() {
            if !is_plain(&scene.name) {
                return Err(format!(
                    "scene {} has the name {:?}: give 1 to 40 letters, digits, - or _",
                    i + 1,
                    shown(&scene.name)
                ));
            }
            if let Some(feature) = scene.features.iter().find(|f| !is_plain(f)) {
                return Err(format!(
                    "scene {} has the feature {:?}: give 1 to 40 letters, digits, - or _",
                    scene.name,
                    shown(feature)
                ));
            }
            let file = Path::new(&scene.scene);
            let outside = file.is_absolute()
                || file
                    .components()
                    .any(|c| matches!(c, std::path::Component::ParentDir));
            if outside && !scene.scene.starts_with("builtin:") && !files_anywhere {
                return Err(format!(
                    "scene {}'s file {:?} is not inside the manifest's folder (give \
                     --scene-files-anywhere to allow it)",
                    scene.name,
                    shown(&scene.scene)
                ));
            }
            if self.scenes[..i].iter().any(|s| s.name == scene.name) {
                return Err(format!("two scenes are named {}", scene.name));
            }
        }
        Ok(())
    }
}

/// 1 to 40 letters, digits, `-` and `_`: what a name in a table may be.
fn is_plain(text: &str) -> bool {
    let plain = |c: char| c.is_ascii_alphanumeric() || c == '-' || c == '_';
    !text.is_empty() && text.len() <= 40 && text.chars().all(plain)
}

/// One configuration of a set's bench: a bench configuration with its slab and
/// accumulation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SetConfig {
    /// Its name in the tables, e.g. `gtao medium single` or `gtao limit off T0.5`.
    pub key: String,
    /// The method, counts, denoise and resolution.
    pub bench: BenchConfig,
    /// The slab, a fraction of R (`None`: infinite).
    pub thickness: Option<f64>,
    /// Temporal accumulation's window (0: none).
    pub temporal: u32,
}

/// Every configuration a set's bench measures on each scene, with `base_thickness` the
/// kernels' default slab.
pub fn set_configurations(base_thickness: Option<f64>) -> Vec<SetConfig> {
    let medium = Preset::Medium.quality();
    let config = |method: Method, count: SampleCount, denoise: Option<Denoise>| {
        let quality = match count {
            SampleCount::Samples(n) => Quality::uniform(n, medium.hbao),
            SampleCount::Horizons(steps) => Quality::uniform(medium.samples, steps),
        };
        BenchConfig {
            method,
            label: String::new(),
            samples: quality.samples,
            steps: quality.hbao,
            blur: denoise.is_some(),
            denoise: denoise.unwrap_or(Denoise::Single),
            normals: NormalSource::Depth,
            resolution: Resolution::Full,
        }
    };
    let mut configs = Vec::new();
    let mut add = |bench: BenchConfig, thickness: Option<f64>, temporal: u32, key: String| {
        configs.push(SetConfig {
            key,
            bench,
            thickness,
            temporal,
        });
    };
    for method in Method::ALL {
        let preset = method.preset_count(Preset::Medium);
        for denoise in [Some(Denoise::Single), Some(Denoise::Separable), None] {
            let bench = BenchConfig {
                label: "medium".into(),
                ..config(method, preset, denoise)
            };
            let key = format!("{} medium {}", method.name(), bench.blur_name());
            add(bench, base_thickness, 0, key);
        }
        let limit = BenchConfig {
            label: "limit".into(),
            ..config(method, limit_count(method), None)
        };
        // gtao at every slab, the kernels' own among them.
        let thicknesses = match method {
            Method::Gtao if !THICKNESSES.contains(&base_thickness) => {
                [&THICKNESSES[..], &[base_thickness]].concat()
            }
            Method::Gtao => THICKNESSES.to_vec(),
            _ => vec![base_thickness],
        };
        for thickness in thicknesses {
            let key = match method {
                Method::Gtao => format!("gtao limit off {}", thickness_name(thickness)),
                _ => format!("{} limit off", method.name()),
            };
            add(limit.clone(), thickness, 0, key);
            if method == Method::Gtao {
                // The march's own input: the prepass's geometric normals.
                let given = BenchConfig {
                    normals: NormalSource::Given,
                    ..limit.clone()
                };
                let key = given_normals_key(thickness);
                add(given, thickness, 0, key);
            }
        }
        // Half resolution denoises with the separable blur (AoSettings::denoise_run).
        let half = BenchConfig {
            label: "medium".into(),
            resolution: Resolution::Half,
            ..config(method, preset, Some(Denoise::Separable))
        };
        add(
            half,
            base_thickness,
            0,
            format!("{} medium half", method.name()),
        );
        if let SampleCount::Horizons(steps) = preset {
            let bench = BenchConfig {
                label: "medium".into(),
                ..config(method, preset, Some(Denoise::Single))
            };
            let key = format!("{} medium single temporal 16", method.name());
            add(bench, base_thickness, 16, key);
            // The medium steps over many directions without denoise: the kernel's own
            // output at those steps, which a denoise averaging its pixels should keep.
            let slices = HorizonSteps::new(CONVERGED_DIRECTIONS, steps.steps);
            let bench = BenchConfig {
                label: "converged".into(),
                ..config(method, SampleCount::Horizons(slices), None)
            };
            add(bench, base_thickness, 0, converged_key(method, steps.steps));
        }
    }
    configs
}

/// The key of gtao's limit row at `thickness` with the prepass's geometric normals: the
/// same input as the march's, so that the two estimators compare like for like.
pub fn given_normals_key(thickness: Option<f64>) -> String {
    format!(
        "gtao limit off {} normals geometric",
        thickness_name(thickness)
    )
}

/// Directions (slices) of the horizon methods' converged rows: the medium steps, enough
/// directions that their mean no longer moves.
pub const CONVERGED_DIRECTIONS: u32 = 32;

/// The key of a horizon method's converged row at `steps`: `gtao 32x8 off`.
fn converged_key(method: Method, steps: u32) -> String {
    format!("{} {CONVERGED_DIRECTIONS}x{steps} off", method.name())
}

/// `T0.5`, `Tinf`: a slab's name in keys and tables.
pub fn thickness_name(thickness: Option<f64>) -> String {
    match thickness {
        Some(t) => format!("T{t}"),
        None => "Tinf".to_string(),
    }
}

/// One configuration measured on one scene.
#[derive(Debug, Clone, Serialize)]
pub struct SetRow {
    /// The configuration.
    pub config: SetConfig,
    /// Median GPU ms of its passes.
    pub ao_ms: f64,
    /// Its error against the reference over interior pixels.
    pub interior: ErrorStats,
}

impl SetRow {
    /// A bench row's figures under its set configuration.
    pub fn of(config: &SetConfig, row: &BenchRow) -> SetRow {
        SetRow {
            config: config.clone(),
            ao_ms: row.ao_ms,
            interior: row.error.interior,
        }
    }
}

/// The march at one thickness on one scene.
#[derive(Debug, Clone, Serialize)]
pub struct MarchRow {
    /// Its slab, a fraction of R (`None`: infinite).
    pub thickness: Option<f64>,
    /// Its error against the reference over interior pixels.
    pub interior: ErrorStats,
}

/// One method's error on one scene, taken apart (interior pixels, k_A units).
#[derive(Debug, Clone, Serialize)]
pub struct Decomposition {
    /// The method.
    pub method: Method,
    /// RMSE of the medium preset with the default denoise against the reference.
    pub total_rmse: Option<f64>,
    /// RMSE of its limit count without denoise against the reference: what its model of the
    /// scene cannot capture, whatever the sampling.
    pub model_rmse: Option<f64>,
    /// Bias of the same.
    pub model_bias: Option<f64>,
    /// RMSE of the medium preset without denoise against the limit: the sampling's share.
    pub sampling_rmse: Option<f64>,
    /// Mean of the medium preset without denoise less the limit's: the bias sampling adds
    /// (occluders missed between steps).
    pub sampling_bias: Option<f64>,
    /// Mean of the denoised image less the raw one: how far the denoise moves the mean.
    pub denoise_shift: Option<f64>,
    /// For the horizon methods, the mean of the denoised image less that of the same steps
    /// over 32 directions without denoise: how far the denoise moves the mean from what
    /// the kernel gives when its directions converge. gtao's k_A is a ratio of sums over
    /// slices, and its one-pass denoise averages pixels as that ratio (weighted by each
    /// pixel's unoccluded arc), which one slice's raw ratio is not.
    pub denoise_shift_converged: Option<f64>,
}

/// Everything measured on one scene of a set.
#[derive(Debug, Clone, Serialize)]
pub struct SceneMeasure {
    /// The scene's name in the set.
    pub name: String,
    /// Its features.
    pub features: Vec<String>,
    /// Its triangles.
    pub triangles: usize,
    /// Its radius.
    pub radius: f64,
    /// Interior pixels measured.
    pub interior_pixels: usize,
    /// The reference's own noise: RMSE between two seeds over sqrt 2.
    pub reference_noise: Option<f64>,
    /// Every configuration.
    pub rows: Vec<SetRow>,
    /// The march at every thickness.
    pub marched: Vec<MarchRow>,
    /// Each method's error taken apart.
    pub decomposition: Vec<Decomposition>,
}

impl SceneMeasure {
    /// The row of `key`.
    pub fn row(&self, key: &str) -> Option<&SetRow> {
        self.rows.iter().find(|r| r.config.key == key)
    }

    /// The march's lowest RMSE and its thickness.
    pub fn best_march(&self) -> Option<(Option<f64>, f64)> {
        lowest(self.marched.iter().map(|m| (m.thickness, m.interior.rmse)))
    }

    /// gtao's lowest limit RMSE with the prepass's geometric normals (the march's input)
    /// over the slabs, and its thickness.
    pub fn best_gtao_given_normals(&self) -> Option<(Option<f64>, f64)> {
        let given = self
            .rows
            .iter()
            .filter(|r| r.config.key == given_normals_key(r.config.thickness));
        lowest(given.map(|r| (r.config.thickness, r.interior.rmse)))
    }
}

/// The thickness with the lowest RMSE of `measured`, and that RMSE (those without one left
/// out).
fn lowest(
    measured: impl Iterator<Item = (Option<f64>, Option<f64>)>,
) -> Option<(Option<f64>, f64)> {
    measured
        .filter_map(|(thickness, rmse)| Some((thickness, rmse?)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
}

/// Each method's decomposition from the scene's images (k_A per pixel, by configuration
/// key) and rows, over the pixels `interior` marks.
/// `base_thickness` is the kernels' slab, whose gtao limit row is the model's.
pub fn decompose(
    rows: &[SetRow],
    images: &BTreeMap<String, Vec<f32>>,
    interior: &[bool],
    base_thickness: Option<f64>,
) -> Vec<Decomposition> {
    let rmse = |key: &str| {
        rows.iter()
            .find(|r| r.config.key == key)
            .and_then(|r| r.interior.rmse)
    };
    let pair = |a: &str, b: &str| -> Option<ErrorStats> {
        Some(compare_masked(images.get(a)?, images.get(b)?, interior))
    };
    Method::ALL
        .into_iter()
        .map(|method| {
            let name = method.name();
            let raw = format!("{name} medium off");
            let limit = match method {
                Method::Gtao => format!("gtao limit off {}", thickness_name(base_thickness)),
                _ => format!("{name} limit off"),
            };
            let denoised = format!("{name} medium single");
            let model = rows.iter().find(|r| r.config.key == limit);
            let sampling = pair(&raw, &limit);
            Decomposition {
                method,
                total_rmse: rmse(&denoised),
                model_rmse: model.and_then(|r| r.interior.rmse),
                model_bias: model.and_then(|r| r.interior.bias),
                sampling_rmse: sampling.and_then(|s| s.rmse),
                sampling_bias: sampling.and_then(|s| s.bias),
                denoise_shift: pair(&denoised, &raw).and_then(|s| s.bias),
                // Only the horizon methods have a converged row.
                denoise_shift_converged: match method.preset_count(Preset::Medium) {
                    SampleCount::Horizons(steps) => {
                        pair(&denoised, &converged_key(method, steps.steps))
                    }
                    SampleCount::Samples(_) => None,
                }
                .and_then(|s| s.bias),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_builtin_set_and_a_manifest_load_and_bad_manifests_are_refused() {
        let set = SceneSet::load("builtin", false).unwrap();
        assert_eq!(set.scenes.len(), 4);
        assert!(set.scenes.iter().all(|s| s.scene.starts_with("builtin:")));
        let dir = std::env::temp_dir().join(format!("vkao-set-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("set.json");
        let write = |text: &str| std::fs::write(&path, text).unwrap();
        write(
            r#"{"name": "rooms", "scenes": [
                {"name": "living", "scene": "living.obj", "eye": [1, 2, 3], "radius": 0.5,
                 "triangles": 7, "models": []},
                {"name": "house", "scene": "builtin:house"}]}"#,
        );
        let spec = path.to_str().unwrap();
        let set = SceneSet::load(spec, false).unwrap();
        assert_eq!(
            set.scenes[0].scene,
            dir.join("living.obj").to_str().unwrap()
        );
        assert_eq!(set.scenes[0].eye, Some([1.0, 2.0, 3.0]));
        assert_eq!(set.scenes[1].scene, "builtin:house");
        for (text, expected) in [
            (
                r#"{"name": "x", "scenes": []}"#,
                "a set holds 1 to 64 scenes, this one 0",
            ),
            (
                r#"{"name": "x", "scenes": [{"name": "a b", "scene": "builtin:plane"}]}"#,
                "scene 1 has the name \"a b\"",
            ),
            (
                r#"{"name": "x", "scenes": [{"name": "a", "scene": "builtin:plane"},
                    {"name": "a", "scene": "builtin:corner"}]}"#,
                "two scenes are named a",
            ),
            (
                r#"{"name": "x"}"#,
                "not a scene set manifest: missing field `scenes`",
            ),
            (
                r#"{"name": "a|b", "scenes": [{"name": "a", "scene": "builtin:plane"}]}"#,
                "the set's name \"a|b\" is not 1 to 40",
            ),
            (
                r#"{"name": "x", "scenes": [{"name": "a", "scene": "builtin:plane",
                    "features": ["thin\nparts"]}]}"#,
                "scene a has the feature \"thin\\nparts\"",
            ),
            (
                r#"{"name": "x", "scenes": [{"name": "a", "scene": "../elsewhere.obj"}]}"#,
                "scene a's file \"../elsewhere.obj\" is not inside the manifest's folder",
            ),
            (
                r#"{"name": "x", "scenes": [{"name": "a", "scene": "/etc/scene.obj"}]}"#,
                "is not inside the manifest's folder",
            ),
        ] {
            write(text);
            let message = SceneSet::load(spec, false).unwrap_err().to_string();
            assert!(message.contains(expected), "{message}");
        }
        // Outside the folder with --scene-files-anywhere: read as given.
        write(r#"{"name": "x", "scenes": [{"name": "a", "scene": "../elsewhere.obj"}]}"#);
        let anywhere = SceneSet::load(spec, true).unwrap();
        assert_eq!(
            anywhere.scenes[0].scene,
            dir.join("../elsewhere.obj").to_str().unwrap()
        );
        let missing = SceneSet::load("no-such-set", false)
            .unwrap_err()
            .to_string();
        assert!(
            missing.contains("not `builtin` nor a readable manifest"),
            "{missing}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn every_configuration_has_its_own_key_and_gtao_has_every_slab() {
        let configs = set_configurations(Some(1.0));
        for (i, c) in configs.iter().enumerate() {
            assert!(configs[i + 1..].iter().all(|d| d.key != c.key), "{}", c.key);
        }
        let keys: Vec<&str> = configs.iter().map(|c| c.key.as_str()).collect();
        for key in [
            "gtao medium single",
            "gtao medium separable",
            "gtao medium off",
            "gtao limit off T0.25",
            "gtao limit off Tinf",
            "gtao limit off T0.5 normals geometric",
            "gtao limit off Tinf normals geometric",
            "hbao limit off",
            "ssao medium half",
            "gtao medium single temporal 16",
            "gtao 32x8 off",
            "hbao 32x8 off",
        ] {
            assert!(keys.contains(&key), "{key}: {keys:?}");
        }
        let inf = configs
            .iter()
            .find(|c| c.key == "gtao limit off Tinf")
            .unwrap();
        assert_eq!(inf.thickness, None);
        assert!(!inf.bench.blur);
        // A slab of the kernels' own outside the sweep is measured too.
        let odd = set_configurations(Some(0.3));
        assert!(odd.iter().any(|c| c.key == "gtao limit off T0.3"));
        assert!(odd
            .iter()
            .any(|c| c.key == "gtao limit off T0.3 normals geometric"
                && c.bench.normals == NormalSource::Given));
        assert_eq!(odd.len(), configs.len() + 2);
    }

    #[test]
    fn the_decomposition_separates_model_sampling_and_denoise() {
        // Four interior pixels; the limit is 0.1 below the reference, the raw preset 0.05
        // below the limit, the denoise moves it up by 0.02.
        let truth = [0.5f32; 4];
        let image = |v: f32| vec![v; 4];
        let images: BTreeMap<String, Vec<f32>> = [
            ("gtao limit off T1", image(0.4)),
            ("gtao medium off", image(0.35)),
            ("gtao medium single", image(0.37)),
            ("gtao 32x8 off", image(0.36)),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect();
        let mask = [true; 4];
        let configs = set_configurations(Some(1.0));
        let rows: Vec<SetRow> = images
            .iter()
            .map(|(key, values)| SetRow {
                config: configs.iter().find(|c| &c.key == key).unwrap().clone(),
                ao_ms: 1.0,
                interior: compare_masked(values, &truth, &mask),
            })
            .collect();
        let parts = decompose(&rows, &images, &mask, Some(1.0));
        let gtao = parts.iter().find(|d| d.method == Method::Gtao).unwrap();
        let near = |a: Option<f64>, b: f64| (a.unwrap() - b).abs() < 1e-6;
        assert!(near(gtao.model_rmse, 0.1) && near(gtao.model_bias, -0.1));
        assert!(near(gtao.sampling_rmse, 0.05) && near(gtao.sampling_bias, -0.05));
        assert!(near(gtao.denoise_shift, 0.02));
        assert!(near(gtao.denoise_shift_converged, 0.01));
        assert!(near(gtao.total_rmse, 0.13));
        // A method measured nowhere has nothing to say.
        let ssao = parts.iter().find(|d| d.method == Method::Ssao).unwrap();
        assert!(ssao.total_rmse.is_none() && ssao.denoise_shift.is_none());
    }
}
