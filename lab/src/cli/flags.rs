//! The library's setting names and the command-line flags that set them: the one place the
//! CLI turns a library error about a setting into a message about a flag.

use vkao::Error;

/// Library setting name -> flag.
const FLAGS: &[(&str, &str)] = &[
    ("radius", "--radius"),
    ("samples", "--samples"),
    ("hbao.directions", "--directions"),
    ("gtao.directions", "--directions"),
    ("hbao.steps", "--steps"),
    ("gtao.steps", "--steps"),
    ("max_radius_px", "--max-radius-px"),
    ("thickness", "--thickness"),
    ("bias_degrees", "--bias"),
    ("blur_radius", "--blur-radius"),
    ("temporal_frames", "--temporal"),
    ("resolution", "--resolution"),
    ("controls.power", "--power"),
    ("controls.intensity", "--intensity"),
    ("controls.fade", "--fade"),
    ("controls.blur_sharpness", "--blur-sharpness"),
    ("tile.group", "--workgroup"),
    ("tile.apron", "--apron"),
    ("width", "--width"),
    ("height", "--height"),
    ("guard_band", "--guard-band"),
    ("fov_y_degrees", "--fov-y"),
    ("near", "--near"),
    ("far", "--far"),
];

/// The one-line message of a failed command: a setting error in terms of its flag, any
/// other error as it reads.
pub fn message(error: &anyhow::Error) -> String {
    let setting = error.chain().find_map(|cause| match cause.downcast_ref() {
        Some(Error::Setting {
            setting,
            valid,
            got,
        }) => Some((*setting, valid, got)),
        _ => None,
    });
    let text = match setting.and_then(|(name, valid, got)| {
        let flag = FLAGS.iter().find(|(s, _)| *s == name)?.1;
        Some(format!("{flag} must be {valid}, got {got}"))
    }) {
        Some(text) => text,
        None => format!("{error:#}"),
    };
    text.replace('\n', " ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use vkao::settings::AoSettings;

    #[test]
    fn setting_errors_name_their_flag() {
        let bad = AoSettings {
            blur_radius: 99,
            ..AoSettings::default()
        };
        let error = anyhow::Error::from(bad.validate().unwrap_err());
        assert_eq!(
            message(&error),
            "--blur-radius must be between 0 and 32 (0: no blur), got 99"
        );
        let other = anyhow::anyhow!("cannot write x");
        assert_eq!(message(&other), "cannot write x");
    }
}
