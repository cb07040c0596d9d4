//! The library's setting names and the command-line flags that set them: the one place the
//! CLI turns a library error or warning about a setting into a message about a flag (a
//! [`vkao::Error::Setting`] by its field, any other message by the names it gives in
//! backticks, the library's convention).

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
    ("reverse_z", "--reverse-z"),
    ("eye", "--eye"),
    ("target", "--target"),
];

/// `text` with every setting it names in backticks (`` `near` ``) written as the flag that
/// sets it (`--near`); a name no flag sets stays as it is.
pub fn in_flags(text: &str) -> String {
    FLAGS
        .iter()
        .fold(text.to_string(), |text, (setting, flag)| {
            text.replace(&format!("`{setting}`"), flag)
        })
}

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
    in_flags(&text).replace('\n', " ")
}

/// The one line of a rendered clap error: its first line, joined with the indented lines
/// that finish it when it ends with a colon (`the following required arguments were not
/// provided:` then `  --baseline <PATH>`), so the line names the flag; clap's usage hints
/// after them are left out.
pub fn clap_message(rendered: &str) -> String {
    let mut lines = rendered.lines();
    let mut message = lines
        .next()
        .unwrap_or("error: invalid arguments")
        .to_string();
    if message.ends_with(':') {
        let rest: Vec<&str> = lines
            .take_while(|l| l.starts_with(' ') && !l.trim().is_empty())
            .map(str::trim)
            .collect();
        if !rest.is_empty() {
            message = format!("{} {}", message, rest.join(", "));
        }
    }
    message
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

    #[test]
    fn settings_named_in_messages_become_their_flags() {
        let precision = vkao::Error::invalid(
            "near plane",
            "standard Z with `near` 1e-7 ...; use `reverse_z`, or `near` 1.2e-3 or more",
        );
        assert_eq!(
            message(&anyhow::Error::from(precision)),
            "invalid near plane: standard Z with --near 1e-7 ...; use --reverse-z, or --near \
             1.2e-3 or more"
        );
        assert_eq!(
            in_flags("scale the scene (and `radius`, `near`, `eye`, `target`) towards 1"),
            "scale the scene (and --radius, --near, --eye, --target) towards 1"
        );
        assert_eq!(
            in_flags("`fov_y_degrees` 60 and `none`"),
            "--fov-y 60 and `none`"
        );
    }

    #[test]
    fn a_clap_error_is_one_line_that_names_the_missing_flag() {
        let rendered = "error: the following required arguments were not provided:\n  \
                        --baseline <PATH>\n\nUsage: vkao bench --baseline <PATH> \
                        --fail-above <RATIO>\n\nFor more information, try '--help'.\n";
        assert_eq!(
            clap_message(rendered),
            "error: the following required arguments were not provided: --baseline <PATH>"
        );
        let rendered = "error: invalid value 'x' for '--frames <N>': invalid digit\n\nFor \
                        more information, try '--help'.\n";
        assert_eq!(
            clap_message(rendered),
            "error: invalid value 'x' for '--frames <N>': invalid digit"
        );
    }
}
