//! A family of plants in one TOML file: a list of motions (scenario files),
//! keys applied to every run (`[all.SECTION]`) and variants, each a set of
//! keys that override the motion's scenario section by section. Every
//! variant runs every motion (`docs/families/physical.toml`).
//!
//! The merge is on the TOML values, so a variant may set any key a scenario
//! accepts and is checked by the same validation as a scenario file.

use std::path::{Path, PathBuf};

use toml::{Table, Value};

use crate::scenario::{MAX_SCENARIO_BYTES, SINGLE_TABLES, Scenario, ScenarioError};

/// One run of a family: a variant on a motion.
#[derive(Debug, Clone)]
pub struct FamilyRun {
    /// The variant's name.
    pub variant: String,
    /// What the variant changes.
    pub description: String,
    /// The motion's scenario name (e.g. `fig7-physical`).
    pub motion: String,
    /// The merged scenario, named `<motion>/<variant>`.
    pub scenario: Scenario,
}

/// A loaded family.
#[derive(Debug, Clone)]
pub struct Family {
    /// The family's name.
    pub name: String,
    /// Variant-major: every motion of the first variant, then the next.
    pub runs: Vec<FamilyRun>,
}

fn err(file: &str, key: &str, reason: impl Into<String>) -> ScenarioError {
    ScenarioError {
        file: file.to_string(),
        key: key.to_string(),
        reason: reason.into(),
    }
}

/// Reads at most [`MAX_SCENARIO_BYTES`] of a regular file (the crate's one
/// bounded reader).
fn read_bounded(path: &Path) -> Result<String, ScenarioError> {
    crate::input::read_text_bounded(path, MAX_SCENARIO_BYTES as u64)
        .map_err(|e| err(&path.display().to_string(), "-", e.to_string()))
}

/// `over`'s keys written into `base`, tables merged key by key.
fn merge(base: &mut Table, over: &Table) {
    for (k, v) in over {
        match (base.get_mut(k), v) {
            (Some(Value::Table(b)), Value::Table(o)) => merge(b, o),
            _ => {
                base.insert(k.clone(), v.clone());
            }
        }
    }
}

/// The sections a variant or `[all]` may override: a scenario's tables
/// (`operator.motion` through `operator`).
fn is_section(k: &str) -> bool {
    SINGLE_TABLES.contains(&k) && !k.contains('.')
}

/// The overriding tables of `t` (a variant or `[all]`), refusing unknown keys.
fn overrides(t: &Table, file: &str, what: &str, extra: &[&str]) -> Result<Table, ScenarioError> {
    let mut out = Table::new();
    for (k, v) in t {
        if extra.contains(&k.as_str()) {
            continue;
        }
        if !is_section(k) {
            let sections: Vec<&str> = SINGLE_TABLES
                .iter()
                .copied()
                .filter(|s| is_section(s))
                .collect();
            return Err(err(
                file,
                &format!("{what}.{k}"),
                format!(
                    "unknown key: a variant sets sections ({})",
                    sections.join(", ")
                ),
            ));
        }
        let Value::Table(section) = v else {
            return Err(err(file, &format!("{what}.{k}"), "must be a table"));
        };
        out.insert(k.clone(), Value::Table(section.clone()));
    }
    Ok(out)
}

fn string_key(t: &Table, key: &str, file: &str, what: &str) -> Result<String, ScenarioError> {
    match t.get(key) {
        Some(Value::String(s)) if !s.is_empty() => Ok(s.clone()),
        _ => Err(err(
            file,
            &format!("{what}.{key}"),
            "a non-empty string is required",
        )),
    }
}

impl Family {
    /// Loads a family file; motion paths are relative to it.
    pub fn load(path: &Path) -> Result<Family, ScenarioError> {
        let file = path.display().to_string();
        let text = read_bounded(path)?;
        let root: Table = toml::from_str(&text).map_err(|e| err(&file, "-", e.to_string()))?;
        for k in root.keys() {
            if !["name", "motions", "all", "variant"].contains(&k.as_str()) {
                return Err(err(&file, k, "unknown key (name, motions, all, variant)"));
            }
        }
        let name = string_key(&root, "name", &file, "family")?;
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        let motions: Vec<PathBuf> = match root.get("motions") {
            Some(Value::Array(a)) if !a.is_empty() => a
                .iter()
                .map(|m| match m {
                    Value::String(s) => Ok(dir.join(s)),
                    _ => Err(err(&file, "motions", "a list of scenario paths")),
                })
                .collect::<Result<_, _>>()?,
            _ => return Err(err(&file, "motions", "a non-empty list of scenario paths")),
        };
        let all = match root.get("all") {
            None => Table::new(),
            Some(Value::Table(t)) => overrides(t, &file, "all", &[])?,
            Some(_) => return Err(err(&file, "all", "must be a table")),
        };
        let variants = match root.get("variant") {
            Some(Value::Array(a)) if !a.is_empty() => a.clone(),
            _ => {
                return Err(err(
                    &file,
                    "variant",
                    "at least one [[variant]] is required",
                ));
            }
        };
        let mut bases = Vec::new();
        for m in &motions {
            let text = read_bounded(m)?;
            let t: Table = toml::from_str(&text)
                .map_err(|e| err(&m.display().to_string(), "-", e.to_string()))?;
            bases.push((m.display().to_string(), t));
        }
        let mut runs = Vec::new();
        let mut names = std::collections::BTreeSet::new();
        for (i, v) in variants.iter().enumerate() {
            let what = format!("variant[{i}]");
            let Value::Table(v) = v else {
                return Err(err(&file, &what, "must be a table"));
            };
            let vname = string_key(v, "name", &file, &what)?;
            if !names.insert(vname.clone()) {
                return Err(err(
                    &file,
                    &what,
                    format!("variant name '{vname}' is used twice"),
                ));
            }
            let description = string_key(v, "description", &file, &what)?;
            let over = overrides(v, &file, &what, &["name", "description"])?;
            for (motion_file, base) in &bases {
                let mut t = base.clone();
                merge(&mut t, &all);
                merge(&mut t, &over);
                let motion = match t.get("name") {
                    Some(Value::String(s)) => s.clone(),
                    _ => motion_file.clone(),
                };
                t.insert("name".into(), Value::String(format!("{motion}-{vname}")));
                let merged = toml::to_string(&t).map_err(|e| err(&file, &what, e.to_string()))?;
                let scenario =
                    Scenario::from_toml_str(&merged, &format!("{file} ({vname} on {motion})"))?;
                runs.push(FamilyRun {
                    variant: vname.clone(),
                    description: description.clone(),
                    motion,
                    scenario,
                });
            }
        }
        Ok(Family { name, runs })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn family_path(name: &str) -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../docs/families/{name}.toml"))
    }

    #[test]
    fn the_physical_family_loads_every_variant_on_both_motions() {
        let f = Family::load(&family_path("physical")).expect("loads");
        assert!(f.runs.len() >= 20, "{} runs", f.runs.len());
        let variants: std::collections::BTreeSet<_> = f.runs.iter().map(|r| &r.variant).collect();
        assert!(variants.len() >= 10);
        for r in &f.runs {
            assert!(r.scenario.fault_detection, "{}", r.scenario.name);
        }
        // A variant's keys reach the plant; [all.nominal] reaches the model
        // and no variant changes it.
        let dead = f
            .runs
            .iter()
            .find(|r| r.variant == "supply-350")
            .expect("supply-350");
        assert!((dead.scenario.plant.supply_pressure_pa - 350e3).abs() < 1e-6);
        assert!((dead.scenario.nominal.supply_pressure_pa - 400e3).abs() < 1e-6);
        let t_p: Vec<f64> = f
            .runs
            .iter()
            .map(|r| r.scenario.nominal.pressure_time_constant_s)
            .collect();
        assert!(t_p.iter().all(|&t| (t - 0.0298).abs() < 1e-12), "{t_p:?}");
    }

    #[test]
    fn the_tuning_set_shares_no_variant_with_the_family() {
        let f = Family::load(&family_path("physical")).expect("family");
        let t = Family::load(&family_path("physical-tuning")).expect("tuning");
        for r in &t.runs {
            assert!(
                f.runs.iter().all(|x| x.variant != r.variant),
                "{}",
                r.variant
            );
        }
    }

    #[test]
    fn unknown_sections_and_repeated_names_are_refused() {
        let dir = std::env::temp_dir().join(format!("family-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let motion = dir.join("m.toml");
        std::fs::write(&motion, "name = \"m\"\nduration_s = 10.0\n").expect("write");
        let fam = dir.join("f.toml");
        std::fs::write(
            &fam,
            "name = \"f\"\nmotions = [\"m.toml\"]\n[[variant]]\nname = \"a\"\ndescription = \"d\"\nplnt = { x = 1 }\n",
        )
        .expect("write");
        let e = Family::load(&fam).expect_err("typo");
        assert!(e.to_string().contains("plnt"), "{e}");
        std::fs::write(
            &fam,
            "name = \"f\"\nmotions = [\"m.toml\"]\n[[variant]]\nname = \"a\"\ndescription = \"d\"\n[[variant]]\nname = \"a\"\ndescription = \"e\"\n",
        )
        .expect("write");
        let e = Family::load(&fam).expect_err("twice");
        assert!(e.to_string().contains("twice"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }
}
