//! Wear states from the physics fast path: a wear-cycle sweep's stiffness states have the mean
//! stiffness reduction the full wear computation predicts, within the table error the summary
//! states; one table serves every trajectory.

use gearwear::config::param::Param;
use gearwear::config::Config;
use gearwear::dynamics::{IntegrationSettings, ModelKind, StiffnessRepresentation};
use gearwear::ensemble::inputs::GearWear;
use gearwear::ensemble::spec::{EnsembleSpec, StiffnessSource};
use gearwear::ensemble::sweep::Sweep;
use gearwear::ensemble::wear_states::{WearModel, WearStates};

#[test]
fn sweep_states_match_the_full_wear_computation() {
    // A coarse stiffness sampling keeps the test fast; the comparison is like for like.
    let config =
        Config::from_toml_str("[wear]\nsteps = 8\n[stiffness]\nsamples_per_period = 64\n").unwrap();
    let model = GearWear {
        config: config.clone(),
        representation: StiffnessRepresentation::Fourier,
        harmonics: 10,
    };
    let kw = config.wear.wear_coefficient_m2_per_n;
    // Indexed by Param::index: load, wear_cycles, wear_coefficient, omega, damping, backlash,
    // fh, x0, v0.
    let fixed = [0.04, 0.0, kw, 1.0, 0.05, 0.5, 0.1, 0.0, 0.0, 0.0, 0.0, 0.0];
    assert_eq!(fixed[Param::WearCoefficient.index()], kw);
    let spec = EnsembleSpec {
        load_per_torque_nm: 0.0,
        fixed,
        psi_rad: 0.0,
        sweeps: vec![Sweep::parse("wear_cycles=0:1e7:3").unwrap()],
        samples: vec![],
        replicates: 1,
        seed: 0,
        settings: IntegrationSettings {
            steps_per_period: 32,
            ..IntegrationSettings::default()
        },
        stiffness: StiffnessSource::Gear {
            representation: StiffnessRepresentation::Fourier,
            harmonics: 10,
            model: ModelKind::Study,
        },
    };
    let w = WearStates::build(&spec, &model).unwrap();
    assert_eq!(w.tables.len(), 3);
    assert!(w.info.exact);
    assert!(
        w.info.table_error_kbar < 1e-4,
        "{}",
        w.info.table_error_kbar
    );
    for (k, cycles) in [0.0, 5e6, 1e7].into_iter().enumerate() {
        let sev = model.severity(kw, cycles);
        let red = gearwear::wear::reduction_at_severity(&config, sev).unwrap();
        // The node mean of a 10-harmonic series sampled at 2S = 64 points is its a0 exactly,
        // the mean of the worn curve normalised by the unworn K_m: 1 - reduction.
        let mean = w.tables[k].mean_mesh_stiffness();
        let tol = w.info.table_error_kbar + 1e-9;
        assert!(
            (mean - (1.0 - red / 100.0)).abs() <= tol,
            "N = {cycles}: {mean} vs {red} %"
        );
        let i = w.index_of(&model, kw, cycles, k as u64).unwrap();
        assert_eq!(i as usize, k);
    }
    // Wear lowers the stiffness (the study: 1.26 % at 1e7 cycles with the calibrated k_w).
    assert!(
        w.tables[2].mean_mesh_stiffness() < w.tables[1].mean_mesh_stiffness()
            && w.tables[1].mean_mesh_stiffness() < w.tables[0].mean_mesh_stiffness()
    );
}
