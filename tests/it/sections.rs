//! Tower sections (FATIGUE.md §1): a static top load F gives M(z) = F (H − z) at every section
//! on both stiffness routes, directly from K u and mode by mode from the moment shapes; the
//! base stress of that load against the tube formula written here.

use std::f64::consts::PI;

use nalgebra::DVector;
use stochtower::model::modal::modal_analysis;
use stochtower::model::presets::{nrel5mw_thesis_flexibility, nrel5mw_thesis_tower};
use stochtower::model::sections::{elastic_moment, modal_moment_shape, Section};
use stochtower::model::stiffness::{
    beam_flexibility, flexibility_from_rows, stiffness_from_flexibility,
};

#[test]
fn a_static_top_load_gives_f_times_the_lever_arm_on_both_routes_and_mode_by_mode() {
    let tower = nrel5mw_thesis_tower();
    let lumped = tower.discretise(20);
    let heights = &lumped.heights_m;
    let top = *heights.last().unwrap();
    assert!((top - tower.height_m).abs() < 1e-9);
    let force_n = 1.0e6;
    let routes = [
        (
            "flexibility matrix",
            flexibility_from_rows(nrel5mw_thesis_flexibility()),
        ),
        ("beam FE", beam_flexibility(&tower, 20, 40).unwrap()),
    ];
    for (name, flex) in routes {
        let k = stiffness_from_flexibility(&flex).unwrap();
        // u = K⁻¹ F e_top (the flexibility's last column times F).
        let mut load = DVector::zeros(20);
        load[19] = force_n;
        let u = k.clone().lu().solve(&load).unwrap();
        let modal = modal_analysis(&k, &lumped.lumped_masses_kg, tower.damping_ratio).unwrap();
        // The thesis' flexibility matrix has two non-positive eigenvalues (MODEL.md §1), which
        // are not modes: the modal sum is complete on the beam route only.
        let complete = modal.modes.len() == 20;
        assert_eq!(
            complete,
            name == "beam FE",
            "{name}: {} modes",
            modal.modes.len()
        );
        for z in [0.0, 0.3 * top, heights[9], 0.95 * top] {
            let exact = force_n * (top - z);
            let direct = elastic_moment(&k, heights, u.as_slice(), z);
            assert!(
                (direct / exact - 1.0).abs() < 1e-9,
                "{name}, z {z}: {direct} vs {exact}"
            );
            if !complete {
                continue;
            }
            // Modal: η_j = φ_jᵀ F / (ω_j² M̃_j), M(z) = Σ_j η_j M_j(z).
            let modal_sum: f64 = modal
                .modes
                .iter()
                .map(|mode| {
                    let eta = mode.top() * force_n
                        / (mode.angular_frequency_rad_per_s.powi(2) * mode.modal_mass_kg);
                    eta * modal_moment_shape(mode, &lumped.lumped_masses_kg, heights, z)
                })
                .sum();
            assert!(
                (modal_sum / exact - 1.0).abs() < 1e-8,
                "{name}, z {z}: modal {modal_sum} vs {exact}"
            );
        }
    }
    // The base stress of that load: F H (D/2) / I with the thesis base (D 6 m, t 0.027 m).
    let base = Section::of(&tower, 0.0);
    let (d, t) = (tower.base_outer_diameter_m, tower.base_wall_thickness_m);
    let i = PI / 64.0 * (d.powi(4) - (d - 2.0 * t).powi(4));
    let expected_mpa = force_n * top * (d / 2.0) / i / 1e6;
    assert!((base.stress_mpa(force_n * top) - expected_mpa).abs() < 1e-9 * expected_mpa);
    assert!((base.diameter_m, base.thickness_m) == (d, t));
}
