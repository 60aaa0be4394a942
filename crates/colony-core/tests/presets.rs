//! Model presets: a config names the set of defaults its unset keys take, so runs made with an
//! older version's defaults can be repeated, and what a run used is recorded in full.

use colony_core::config::ModelConfig;
use colony_core::{Config, Preset};

#[test]
fn the_old_preset_restores_the_first_defaults_and_given_keys_win() {
    let old = Config::from_toml_str("[model]\npreset = \"v0.1\"\n").unwrap();
    assert_eq!(old.model, ModelConfig::preset(Preset::V0_1));
    assert_eq!(old.model.gamma_b, 0.01);
    assert_eq!(old.model.kbt, 0.1);
    assert_eq!(old.model.r_c, 1.27);

    let mixed = Config::from_toml_str("[model]\npreset = \"v0.1\"\nG = 22.0\n").unwrap();
    assert_eq!(mixed.model.g, 22.0);
    assert_eq!(mixed.model.gamma_b, 0.01);

    // No preset: today's defaults, which is what an empty config means; they differ from
    // v0.1 in the calibrated substrate friction only.
    let now = Config::from_toml_str("").unwrap();
    assert_eq!(now.model.preset, Preset::V0_2);
    assert_eq!(now.model, ModelConfig::default());
    assert_eq!(now.model.gamma_b, 0.2236);
    assert_eq!(
        ModelConfig {
            preset: Preset::V0_1,
            gamma_b: 0.01,
            ..now.model.clone()
        },
        old.model
    );
    // D_R follows the friction through the Einstein relation D_R = 3 k_BT/(γ_b σ²) (where
    // there is motility for it to act on).
    let p = Config::from_toml_str("[model]\nv0 = 1.0\n")
        .unwrap()
        .params()
        .unwrap();
    assert!(
        (p.d_r - 3.0 * 0.1 / (0.2236 / 0.01)).abs() < 1e-12,
        "{}",
        p.d_r
    );
}

#[test]
fn a_written_config_reads_back_the_same_under_every_preset() {
    for p in Preset::ALL {
        let text = format!("[model]\npreset = \"{}\"\nv0 = 42.1\n", p.name());
        let c = Config::from_toml_str(&text).unwrap();
        let again = Config::from_toml_str(&c.to_toml_string()).unwrap();
        assert_eq!(c, again, "preset {}", p.name());
        assert!(
            c.to_toml_string()
                .contains(&format!("preset = \"{}\"", p.name()))
        );
    }
}

#[test]
fn an_unknown_preset_is_refused_with_the_allowed_names() {
    let e = Config::from_toml_str("[model]\npreset = \"v9\"\n")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("v9") && e.contains("v0.1") && e.contains("v0.2") && e.contains("fig1e"),
        "{e}"
    );
}

/// A file naming a preset gets it too (it once bypassed the overlay and got today's
/// defaults under the old preset's name).
#[test]
fn a_file_naming_the_old_preset_gets_its_defaults() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("old.toml");
    std::fs::write(&path, "[model]\npreset = \"v0.1\"\nG = 22.0\n").unwrap();
    let c = Config::from_file(&path).unwrap();
    assert_eq!(c.model.gamma_b, ModelConfig::preset(Preset::V0_1).gamma_b);
    assert_eq!(c.model.g, 22.0);
    std::fs::write(&path, "[model]\nnope = 1\n").unwrap();
    let e = Config::from_file(&path).unwrap_err().to_string();
    assert!(e.contains("old.toml") && e.contains("nope"), "{e}");
}

#[test]
fn the_motile_presets_change_only_their_calibrated_keys() {
    let v02 = ModelConfig::preset(Preset::V0_2);
    let v03 = ModelConfig::preset(Preset::V0_3);
    assert_eq!((v03.gamma_b, v03.r_elj), (0.06, Some(2.3)));
    assert_eq!(
        ModelConfig {
            preset: Preset::V0_2,
            gamma_b: v02.gamma_b,
            r_elj: None,
            ..v03
        },
        v02
    );
    let f = ModelConfig::preset(Preset::Fig1e);
    assert_eq!(
        ModelConfig {
            preset: Preset::V0_2,
            gamma_b: v02.gamma_b,
            ..f
        },
        v02
    );
    // R_ELJ reaches the parameters; without it the ELJ is cut at R_PP.
    let p = Config::from_toml_str("[model]\npreset = \"v0.3\"\n")
        .unwrap()
        .params()
        .unwrap();
    assert_eq!((p.r_elj, p.r_pp), (2.3, 2.8));
    let p = Config::from_toml_str("").unwrap().params().unwrap();
    assert_eq!(p.r_elj, p.r_pp);
}
