//! What a run of the lab computes: the library's screen-space methods ([`vkao::Method`],
//! each described by its [`vkao::settings::method::MethodSpec`]) and the methods only the lab
//! has, computed on the CPU: the ray-traced reference and the march over the depth buffer. `--method` lists, report names,
//! file names and plot colours of all of them come from here.

use std::fmt;

use serde::{Serialize, Serializer};
use vkao::error::{Error, Result};
use vkao::Method;

/// One method a run can compute.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LabMethod {
    /// A screen-space method of the library, a GPU kernel.
    ScreenSpace(Method),
    /// The ray-traced ground truth (Embree, on the CPU): [`crate::reference`].
    Reference,
    /// The reference's rays marched over the frame's depth buffer (on the CPU):
    /// [`crate::marched`].
    Marched,
}

/// What the lab needs to know of a method.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LabSpec {
    /// The lowercase name `--method`, files and reports use.
    pub name: &'static str,
    /// Its colour in plots (sRGB).
    pub plot_rgb: [u8; 3],
}

impl LabMethod {
    /// The methods only the lab computes, in report order (after the library's).
    pub const LAB_ONLY: [LabMethod; 2] = [LabMethod::Marched, LabMethod::Reference];

    /// Every method, in report order: the library's ([`Method::ALL`]), then the lab's own.
    pub fn all() -> Vec<LabMethod> {
        Method::ALL
            .into_iter()
            .map(LabMethod::ScreenSpace)
            .chain(Self::LAB_ONLY)
            .collect()
    }

    /// The method's description: a screen-space method's from the library's table, the
    /// lab's own here.
    pub fn spec(self) -> LabSpec {
        match self {
            LabMethod::ScreenSpace(method) => {
                let spec = method.spec();
                LabSpec {
                    name: spec.name,
                    plot_rgb: spec.plot_rgb,
                }
            }
            LabMethod::Reference => LabSpec {
                name: "reference",
                plot_rgb: [0, 0, 0],
            },
            LabMethod::Marched => LabSpec {
                name: "marched",
                plot_rgb: [128, 64, 160],
            },
        }
    }

    /// The lowercase name, as `--method`, files and reports use it.
    pub fn name(self) -> &'static str {
        self.spec().name
    }

    /// The library's method, for a screen-space one.
    pub fn screen_space(self) -> Option<Method> {
        match self {
            LabMethod::ScreenSpace(method) => Some(method),
            LabMethod::Reference | LabMethod::Marched => None,
        }
    }

    /// Parses the command line's `--method`: `none`, `all` (every method, the lab's own
    /// included) or a comma-separated list of names, without duplicates.
    pub fn parse_list(list: &str) -> Result<Vec<LabMethod>> {
        let all = LabMethod::all();
        let names: Vec<&str> = all.iter().map(|m| m.name()).collect();
        let list = list.trim();
        if list == "none" {
            return Ok(Vec::new());
        }
        if list == "all" {
            return Ok(all);
        }
        if list.is_empty() {
            return Err(Error::invalid(
                "method",
                format!("--method is empty (give {}, all or none)", names.join(", ")),
            ));
        }
        let mut methods = Vec::new();
        for name in list.split(',').map(str::trim) {
            let alone = match name {
                "none" => Some("`none` (depth only)"),
                "all" => Some("`all` (every method)"),
                _ => None,
            };
            if let Some(what) = alone {
                return Err(Error::invalid(
                    "method",
                    format!("{what} stands alone in --method; it cannot be combined with other names, got `{list}`"),
                ));
            }
            if name.is_empty() {
                return Err(Error::invalid(
                    "method",
                    format!("--method has an empty name in `{list}`"),
                ));
            }
            let Some(&method) = all.iter().find(|m| m.name() == name) else {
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

impl From<Method> for LabMethod {
    fn from(method: Method) -> LabMethod {
        LabMethod::ScreenSpace(method)
    }
}

impl fmt::Display for LabMethod {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl Serialize for LabMethod {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lists_parse() {
        assert!(LabMethod::parse_list("none").unwrap().is_empty());
        let all = LabMethod::parse_list("all").unwrap();
        assert_eq!(all.len(), Method::ALL.len() + 2);
        assert_eq!(all.last(), Some(&LabMethod::Reference));
        assert_eq!(
            LabMethod::parse_list("hemi, reference,hemi").unwrap(),
            [LabMethod::ScreenSpace(Method::Hemi), LabMethod::Reference]
        );
        assert_eq!(
            LabMethod::parse_list("gtao,marched").unwrap(),
            [LabMethod::ScreenSpace(Method::Gtao), LabMethod::Marched]
        );
        let err = LabMethod::parse_list("ssao,fancy").unwrap_err().to_string();
        let names: Vec<&str> = all.iter().map(|m| m.name()).collect();
        let choices = format!("(choose from {}, all, none)", names.join(", "));
        assert!(err.contains("`fancy`") && err.contains(&choices), "{err}");
        assert!(
            choices.starts_with("(choose from ssao, hemi, hbao, gtao")
                && choices.ends_with(", marched, reference, all, none)"),
            "{choices}"
        );
        assert_eq!(
            LabMethod::parse_list("none,ssao").unwrap_err().to_string(),
            "invalid method: `none` (depth only) stands alone in --method; it cannot be \
             combined with other names, got `none,ssao`"
        );
        let err = LabMethod::parse_list("gtao,all").unwrap_err().to_string();
        assert!(err.contains("`all` (every method) stands alone"), "{err}");
        let err = LabMethod::parse_list("gtao,,ssao").unwrap_err().to_string();
        assert!(err.contains("empty name in `gtao,,ssao`"), "{err}");
    }

    #[test]
    fn names_are_unique_and_serialize_as_themselves() {
        let all = LabMethod::all();
        for (i, a) in all.iter().enumerate() {
            assert!(all[i + 1..].iter().all(|b| b.name() != a.name()), "{a}");
            assert_eq!(
                serde_json::to_value(a).unwrap(),
                serde_json::json!(a.name())
            );
            // The library's methods serialize as their names too (bench rows, timing rows).
            if let Some(method) = a.screen_space() {
                assert_eq!(
                    serde_json::to_value(method).unwrap(),
                    serde_json::json!(a.name())
                );
            }
        }
        assert_eq!(LabMethod::Reference.screen_space(), None);
        assert_eq!(LabMethod::Marched.screen_space(), None);
        assert_eq!(
            LabMethod::from(Method::Gtao).screen_space(),
            Some(Method::Gtao)
        );
        assert_eq!(
            LabMethod::from(Method::Hbao).spec().plot_rgb,
            Method::Hbao.spec().plot_rgb
        );
    }
}
