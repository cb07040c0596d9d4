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
    ("off_centre", "--off-centre"),
    ("near", "--near"),
    ("far", "--far"),
    ("reverse_z", "--reverse-z"),
    ("eye", "--eye"),
    ("target", "--target"),
];

/// `text` with every setting it names in backticks (`` `near` ``) written as the flag that
/// sets it (`--near`), except where the text gives the setting's value (`` `near` 1e-7 ``,
/// the library's form for "the value used") and the user gave no such flag: that value was
/// the default, and reads so (`the default near 1e-7`). A name no flag sets stays as it is.
pub fn in_flags(text: &str) -> String {
    in_flags_given(text, given_flags())
}

fn in_flags_given(text: &str, given: &[String]) -> String {
    FLAGS
        .iter()
        .fold(text.to_string(), |text, (setting, flag)| {
            let quoted = format!("`{setting}`");
            let was_given = given.iter().any(|g| g == flag);
            let mut pieces = text.split(&quoted);
            let mut out = pieces.next().unwrap_or_default().to_string();
            for piece in pieces {
                let gives_value = piece
                    .strip_prefix(' ')
                    .is_some_and(|rest| rest.starts_with(|c: char| c.is_ascii_digit() || c == '-'));
                if gives_value && !was_given {
                    out.push_str(&format!("the default {}", flag.trim_start_matches('-')));
                } else {
                    out.push_str(flag);
                }
                out.push_str(piece);
            }
            out
        })
}

/// The long flags the command line gave, as [`remember_given`] recorded them.
static GIVEN: std::sync::OnceLock<Vec<String>> = std::sync::OnceLock::new();

/// Records the long flags of the command line, for the messages to tell a flag given from
/// a default ([`given`]).
pub fn remember_given(args: &[std::ffi::OsString]) {
    let _ = GIVEN.set(given(args));
}

/// The long flags `args` give (`--near` for `--near 0.1` and `--near=0.1`), up to a `--`
/// that ends them.
fn given(args: &[std::ffi::OsString]) -> Vec<String> {
    args.iter()
        .filter_map(|arg| arg.to_str())
        .take_while(|arg| *arg != "--")
        .filter(|arg| arg.starts_with("--"))
        .map(|arg| arg.split('=').next().unwrap_or(arg).to_string())
        .collect()
}

fn given_flags() -> &'static [String] {
    GIVEN.get().map_or(&[], Vec::as_slice)
}

/// The one-line message of a failed command: a setting error in terms of its flag where the
/// user gave that flag, and as the setting's default otherwise, so that no message blames a
/// flag nobody gave for its value (likewise for settings named in backticks: [`in_flags`]);
/// any other error as it reads.
pub fn message(error: &anyhow::Error) -> String {
    message_given(error, given_flags())
}

fn message_given(error: &anyhow::Error, given: &[String]) -> String {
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
        Some(if given.iter().any(|g| g == flag) {
            format!("{flag} must be {valid}, got {got}")
        } else {
            format!("the default {name} must be {valid}, got {got} (no {flag} was given)")
        })
    }) {
        Some(text) => text,
        None => format!("{error:#}"),
    };
    in_flags_given(&text, given).replace('\n', " ")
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
    // A negative number for a count: clap names the type's whole range (`-5 is not in
    // 0..=4294967295`, or `invalid digit found in string`), not what is wrong with it.
    if let Some((_, value)) = message.split_once("invalid value '-") {
        let negative = value.starts_with(|c: char| c.is_ascii_digit() || c == '.');
        if let (true, Some((flag, why))) = (negative, message.split_once("': ")) {
            let unsigned =
                why.contains(" is not in 0..=") || why == "invalid digit found in string";
            if unsigned {
                message = format!("{flag}': it takes a count, which cannot be negative");
            }
        }
    } else if let Some((flag, why)) = message.split_once("': ") {
        // A count past the type's range: clap names the range of u32, not the flag's.
        if why.contains(" is not in 0..=") {
            message = format!("{flag}': too large a count (see --help for its range)");
        }
    }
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
        let given = given(&["vkao".into(), "--blur-radius=99".into()]);
        assert_eq!(
            message_given(&error, &given),
            "--blur-radius must be between 0 and 32 (0: no blur), got 99"
        );
        let other = anyhow::anyhow!("cannot write x");
        assert_eq!(message_given(&other, &given), "cannot write x");
    }

    #[test]
    fn a_setting_no_flag_gave_is_its_default_not_a_flag() {
        let bad = AoSettings {
            radius: 1e20,
            ..AoSettings::default()
        };
        let error = anyhow::Error::from(bad.validate().unwrap_err());
        let given = given(&[
            "vkao".into(),
            "--steps".into(),
            "4".into(),
            "--".into(),
            "--radius".into(),
        ]);
        assert_eq!(given, ["--steps"]);
        let text = message_given(&error, &given);
        assert!(
            text.starts_with("invalid radius: the default radius 1e20 is beyond "),
            "{text}"
        );
        let text = message_given(&error, &["--radius".to_string()]);
        assert!(
            text.starts_with("invalid radius: --radius 1e20 is beyond "),
            "{text}"
        );
        let far = anyhow::Error::from(vkao::Error::Setting {
            setting: "far",
            valid: "greater than near (1e300)".to_string(),
            got: "200".to_string(),
        });
        assert_eq!(
            message_given(&far, &given),
            "the default far must be greater than near (1e300), got 200 (no --far was given)"
        );
    }

    #[test]
    fn settings_named_in_messages_become_their_flags() {
        let precision = vkao::Error::invalid(
            "near plane",
            "standard Z with `near` 1e-7 ...; use `reverse_z`, or a `near` of 1.2e-3 or more",
        );
        let precision = anyhow::Error::from(precision);
        assert_eq!(
            message_given(&precision, &["--near".to_string()]),
            "invalid near plane: standard Z with --near 1e-7 ...; use --reverse-z, or a --near \
             of 1.2e-3 or more"
        );
        // The value was the default: advice still names the flags.
        assert_eq!(
            message_given(&precision, &[]),
            "invalid near plane: standard Z with the default near 1e-7 ...; use --reverse-z, or \
             a --near of 1.2e-3 or more"
        );
        assert_eq!(
            in_flags("scale the scene (and `radius`, `near`, `eye`, `target`) towards 1"),
            "scale the scene (and --radius, --near, --eye, --target) towards 1"
        );
        assert_eq!(
            in_flags_given("`fov_y_degrees` 60 and `none`", &["--fov-y".to_string()]),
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
        assert_eq!(
            clap_message(
                "error: invalid value '4294967296' for '--spp <N>': 4294967296 is not in \
                 0..=4294967295\n"
            ),
            "error: invalid value '4294967296' for '--spp <N>': too large a count (see --help \
             for its range)"
        );
        // A vector's own error stays.
        let vector = "error: invalid value '-1,2' for '--eye <X,Y,Z>': expected X,Y,Z\n";
        assert_eq!(clap_message(vector), vector.trim_end());
        for rendered in [
            "error: invalid value '-5' for '--samples <N>': -5 is not in 0..=4294967295\n",
            "error: invalid value '-5' for '--samples <N>': invalid digit found in string\n",
        ] {
            assert_eq!(
                clap_message(rendered),
                "error: invalid value '-5' for '--samples <N>': it takes a count, which cannot \
                 be negative"
            );
        }
    }
}
