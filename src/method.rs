//! The AO methods and their names, as used everywhere (CLI, files, reports).

use serde::Serialize;

use crate::error::{Error, Result};

/// An ambient-occlusion method of the conventions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Crytek SSAO: samples in a sphere, no normals.
    Ssao,
    /// Normal-oriented hemisphere SSAO.
    Hemi,
    /// Horizon-based AO (Bavoil and Sainz).
    Hbao,
    /// Ground-truth-based horizon AO (Jimenez et al.).
    Gtao,
    /// Ray-traced ground truth.
    Reference,
}

impl Method {
    /// Every method, in report order.
    pub const ALL: [Method; 5] = [
        Method::Ssao,
        Method::Hemi,
        Method::Hbao,
        Method::Gtao,
        Method::Reference,
    ];

    /// The screen-space methods, computed on the GPU.
    pub const SCREEN_SPACE: [Method; 4] = [Method::Ssao, Method::Hemi, Method::Hbao, Method::Gtao];

    /// The lowercase name, as the CLI, files and reports use it.
    pub fn name(self) -> &'static str {
        match self {
            Method::Ssao => "ssao",
            Method::Hemi => "hemi",
            Method::Hbao => "hbao",
            Method::Gtao => "gtao",
            Method::Reference => "reference",
        }
    }

    /// Whether this is a GPU kernel (everything but the ray-traced reference).
    pub fn is_screen_space(self) -> bool {
        self != Method::Reference
    }

    /// Parses `none`, `all` (every method, the reference included) or a comma-separated list
    /// of names, without duplicates.
    pub fn parse_list(list: &str) -> Result<Vec<Method>> {
        let list = list.trim();
        if list == "none" {
            return Ok(Vec::new());
        }
        if list == "all" {
            return Ok(Method::ALL.to_vec());
        }
        let mut methods = Vec::new();
        for name in list.split(',').map(str::trim) {
            let Some(method) = Method::ALL.into_iter().find(|m| m.name() == name) else {
                let names: Vec<&str> = Method::ALL.iter().map(|m| m.name()).collect();
                return Err(Error::invalid(
                    "method",
                    format!(
                        "unknown method `{name}` in --method (choose from {}, all, none)",
                        names.join(", ")
                    ),
                ));
            };
            if !methods.contains(&method) {
                methods.push(method);
            }
        }
        Ok(methods)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lists_parse() {
        assert!(Method::parse_list("none").unwrap().is_empty());
        assert_eq!(Method::parse_list("all").unwrap(), Method::ALL);
        assert_eq!(
            Method::parse_list("hemi, ssao,hemi").unwrap(),
            [Method::Hemi, Method::Ssao]
        );
        let err = Method::parse_list("ssao,fancy").unwrap_err().to_string();
        assert!(err.contains("`fancy`"), "{err}");
        assert!(!Method::Reference.is_screen_space());
    }
}
