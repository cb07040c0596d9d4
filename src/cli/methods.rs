//! The `--method` list.

use anyhow::{bail, Result};

/// Every AO method name of the conventions, in report order.
pub const METHODS: &[&str] = &["ssao", "hemi", "hbao", "gtao", "reference"];

/// The methods this build computes. The others are accepted names whose kernels are still to
/// come; asking for one is an error rather than a silent skip.
const AVAILABLE: &[&str] = &[];

/// Parses `none`, `all` or a comma-separated list of method names, without duplicates.
pub fn parse_methods(list: &str) -> Result<Vec<&'static str>> {
    let list = list.trim();
    if list == "none" {
        return Ok(Vec::new());
    }
    if list == "all" {
        return Ok(METHODS.to_vec());
    }
    let mut methods = Vec::new();
    for name in list.split(',').map(str::trim) {
        let Some(&method) = METHODS.iter().find(|&&m| m == name) else {
            bail!(
                "unknown method `{name}` in --method (choose from {}, all, none)",
                METHODS.join(", ")
            );
        };
        if !methods.contains(&method) {
            methods.push(method);
        }
    }
    Ok(methods)
}

/// Fails for a method this build cannot compute yet.
pub fn check_available(methods: &[&str]) -> Result<()> {
    if let Some(missing) = methods.iter().find(|m| !AVAILABLE.contains(m)) {
        bail!("method `{missing}` is not implemented in this version of vkao (use --method none)");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lists_parse() {
        assert!(parse_methods("none").unwrap().is_empty());
        assert_eq!(parse_methods("all").unwrap(), METHODS);
        assert_eq!(parse_methods("gtao, ssao,gtao").unwrap(), ["gtao", "ssao"]);
        let err = parse_methods("ssao,fancy").unwrap_err().to_string();
        assert!(err.contains("`fancy`"), "{err}");
        assert!(check_available(&[]).is_ok());
        assert!(check_available(&["gtao"]).is_err());
    }
}
