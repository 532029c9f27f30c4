//! The turbine in the time domain (Rotor II, `monte-carlo`): the quasi-steady table against the
//! BEM it tabulates, and the nonlinear simulation at small amplitude against the linearised,
//! controlled turbine of the frequency domain — two independent derivations of the same
//! dynamics (one integrates the BEM's table and DISCON's discrete logic, the other uses the
//! BEM's implicit derivatives and the loops' transfer functions).

use realfft::num_complex::Complex64;
use stochtower::rotor::bem::OperatingPoint;
use stochtower::rotor::response::TowerMode;
use stochtower::rotor::simulate::{
    quasi_steady_table, table_pitches_rad, table_tip_speed_ratios, TimeDomainTurbine,
};
use stochtower::rotor::table::PerformanceTable;
use stochtower::rotor::{nrel5mw, LinearTurbine};

/// The NREL 5-MW's table at the mean wind `v` (its Mach number; see `quasi_steady_table`).
fn table(v: f64) -> PerformanceTable {
    quasi_steady_table(
        &nrel5mw::turbine().rotor,
        &table_tip_speed_ratios(),
        &table_pitches_rad(),
        v,
    )
    .expect("the NREL 5-MW's table")
}

/// A tower mode of the onshore tower's size: 0.32 Hz, 1 % damping, the hub's participation 1.
fn mode() -> TowerMode {
    let mass = 4.4e5;
    let wn = 2.0 * std::f64::consts::PI * 0.32;
    TowerMode {
        modal_mass_kg: mass,
        modal_stiffness_n_per_m: mass * wn * wn,
        modal_damping_kg_per_s: 2.0 * 0.01 * mass * wn,
        participation: 1.0,
        output: 1.0,
        steady_modal_force_n: 0.0,
    }
}

/// The table at each wind's mean speed: its thrust and torque at the steady states of 5, 8, 11,
/// 14 and 18 m/s within 0.2 % of the BEM's there (cubic interpolation on steps of 0.25 in λ
/// and 0.5° in pitch; the bilinear table is 0.18 % off at 18 m/s, where C_t curves most in
/// pitch), at 24 m/s within 0.5 %: there (λ 3.3, pitch 21.8°) the outboard stations run at
/// negative angles of attack, where the polars' piecewise-linear tables put kinks into
/// C_t(λ, θ) finer than the grid (interpolants on steps of 0.1 and 0.25 differ by 0.7 %).
#[test]
fn the_quasi_steady_table_holds_the_bems_loads() {
    let turbine = nrel5mw::turbine();
    let rotor = &turbine.rotor;
    let arm = rotor.tip_radius_m * rotor.precone_rad.cos();
    for (v, tol) in [
        (5.0, 2e-3),
        (8.0, 2e-3),
        (11.0, 2e-3),
        (14.0, 2e-3),
        (18.0, 2e-3),
        (24.0, 5e-3),
    ] {
        let s = turbine.steady_state(v, 0.0).unwrap();
        let bem = rotor
            .loads(&OperatingPoint {
                wind_m_per_s: v,
                rotor_speed_rad_per_s: s.rotor_speed_rad_per_s,
                pitch_rad: s.pitch_rad,
                shear_exponent: 0.0,
            })
            .unwrap();
        let lambda = s.rotor_speed_rad_per_s * arm / v;
        let q = 0.5 * 1.225 * rotor.swept_area_m2() * v * v;
        let table = table(v);
        let (ct, cq) = table.coefficients_cubic(lambda, s.pitch_rad);
        let (thrust, torque) = (q * ct, q * arm * cq);
        assert!(
            (thrust - bem.thrust_n).abs() < tol * bem.thrust_n,
            "{v} m/s: thrust {thrust} against the BEM's {}",
            bem.thrust_n
        );
        assert!(
            (torque - bem.torque_n_m).abs() < tol * bem.torque_n_m,
            "{v} m/s: torque {torque} against the BEM's {}",
            bem.torque_n_m
        );
    }
}

/// The fundamental of `x` at ω over whole periods: its complex amplitude (x ≈ Re(A e^{iωt})).
fn fundamental(x: &[f64], dt: f64, omega: f64) -> Complex64 {
    let period = (2.0 * std::f64::consts::PI / (omega * dt)).round() as usize;
    let n = (x.len() / period) * period;
    let mean = x[..n].iter().sum::<f64>() / n as f64;
    let mut a = Complex64::new(0.0, 0.0);
    for (k, xk) in x[..n].iter().enumerate() {
        let t = k as f64 * dt;
        a += (xk - mean) * Complex64::new((omega * t).cos(), -(omega * t).sin());
    }
    a * 2.0 / n as f64
}

/// A wind of 0.02 m/s amplitude at ω on the mode: the simulated η's amplitude and phase against
/// the linear η/v = φ T_u / (K̃ − M̃ω² + iωC̃ + iωφ² T_u) at 6 and 10 m/s (the torque law, no
/// pitch action; not 8 m/s, whose steady state sits on the corner of regions 1½ and 2, where no
/// linearisation holds both sides) and 18 m/s (the PI pitch loop), from the loops' band (0.05 rad/s) through the tower's
/// resonance (2.01 rad/s) to 3P (3.8 rad/s at 18 m/s). At Δt = 0.01 s the discrete controller's
/// half-step lag and filter are within 0.5 % of the continuous ones; the table's piecewise-linear
/// slopes and the BEM's implicit derivatives agree to about 1 %: 3 % in magnitude, 0.05 rad.
#[test]
fn the_simulation_at_small_amplitude_is_the_linearised_turbine() {
    let turbine = nrel5mw::turbine();
    let dt = 0.01;
    for v in [6.0, 10.0, 18.0] {
        let lin = LinearTurbine::at(turbine, v, 0.0).unwrap();
        let m = mode();
        let table = table(v);
        let sim = TimeDomainTurbine {
            turbine,
            table: &table,
            mode: m,
            coupled: &[],
            time_step_s: dt,
        };
        for omega in [0.05, 0.5, 2.0, 3.8] {
            let a = 0.02;
            let period_s = 2.0 * std::f64::consts::PI / omega;
            let transient_s = 200.0_f64.max(2.0 * period_s);
            let duration_s = transient_s + (4.0 * period_s).max(60.0);
            let steps = (duration_s / dt) as usize;
            let skip = (transient_s / dt) as usize;
            let wind: Vec<f64> = (0..steps)
                .map(|k| a * (omega * k as f64 * dt).cos())
                .collect();
            let rec = sim.simulate(&lin.steady, &wind, skip, &|| false).unwrap();
            // The kept record starts at step `skip`: its phase reference is t = skip·Δt.
            let got = fundamental(&rec.eta, dt, omega)
                * Complex64::from_polar(1.0, -omega * skip as f64 * dt)
                / a;
            let t = lin.thrust_per_wind(omega);
            let s = Complex64::new(0.0, omega);
            let want = t * m.participation
                / (m.modal_stiffness_n_per_m - m.modal_mass_kg * omega * omega
                    + s * m.modal_damping_kg_per_s
                    + s * t * m.participation * m.participation);
            let phase = (got / want).arg();
            assert!(
                (got.norm() / want.norm() - 1.0).abs() < 0.03 && phase.abs() < 0.05,
                "{v} m/s, ω {omega}: η/v {got} against the linear {want} (ratio {}, phase {phase})",
                got.norm() / want.norm()
            );
            assert_eq!(rec.off_table_steps, 0, "{v} m/s, ω {omega}");
        }
    }
}

/// A table of a cubic in λ times a cubic in θ (plus a product term) on non-uniform axes: the
/// cubic lookup reproduces it exactly inside the table (4-point Lagrange is exact for cubics),
/// holds the edge values outside it, and on an axis of two or three nodes falls back to linear
/// interpolation, exact for a function linear along that axis.
#[test]
fn the_cubic_lookup_is_exact_for_cubics_and_holds_the_edges() {
    let ct = |l: f64, p: f64| {
        1.0 + 2.0 * l - 0.5 * l * l + 0.1 * l.powi(3) + p - 0.3 * p * p + 0.7 * l * p
    };
    let cq = |l: f64, p: f64| 0.2 - 0.05 * l + 0.01 * l.powi(3) - 2.0 * p.powi(3) + 0.1 * l * l * p;
    let table =
        |ls: &[f64], ps: &[f64], f: &dyn Fn(f64, f64) -> f64, g: &dyn Fn(f64, f64) -> f64| {
            PerformanceTable {
                tip_speed_ratio: ls.to_vec(),
                pitch_rad: ps.to_vec(),
                power_coefficient: ls
                    .iter()
                    .map(|l| ps.iter().map(|p| l * g(*l, *p)).collect())
                    .collect(),
                thrust_coefficient: ls
                    .iter()
                    .map(|l| ps.iter().map(|p| f(*l, *p)).collect())
                    .collect(),
                torque_coefficient: ls
                    .iter()
                    .map(|l| ps.iter().map(|p| g(*l, *p)).collect())
                    .collect(),
            }
        };
    let ls = [1.0, 1.5, 2.5, 3.0, 4.2, 5.0, 7.0];
    let ps = [-0.05, 0.0, 0.03, 0.1, 0.12, 0.3];
    let t = table(&ls, &ps, &ct, &cq);
    for l in [1.0, 1.2, 2.0, 2.9, 3.7, 4.9, 6.3, 7.0] {
        for p in [-0.05, -0.01, 0.02, 0.07, 0.11, 0.2, 0.3] {
            let (a, b) = t.coefficients_cubic(l, p);
            assert!(
                (a - ct(l, p)).abs() < 1e-12,
                "C_t at {l}, {p}: {a} against {}",
                ct(l, p)
            );
            assert!(
                (b - cq(l, p)).abs() < 1e-12,
                "C_q at {l}, {p}: {b} against {}",
                cq(l, p)
            );
        }
    }
    // Four nodes are enough for the cubic.
    let t4 = table(&[1.0, 2.0, 3.5, 5.0], &[0.0, 0.1, 0.15, 0.3], &ct, &cq);
    for (l, p) in [(1.3, 0.05), (2.7, 0.12), (4.4, 0.25)] {
        let (a, b) = t4.coefficients_cubic(l, p);
        assert!(
            (a - ct(l, p)).abs() < 1e-12 && (b - cq(l, p)).abs() < 1e-12,
            "4 nodes at {l}, {p}"
        );
    }
    // Outside: the edge values.
    assert_eq!(
        t.coefficients_cubic(0.2, -0.4),
        t.coefficients_cubic(1.0, -0.05)
    );
    assert_eq!(
        t.coefficients_cubic(9.0, 0.5),
        t.coefficients_cubic(7.0, 0.3)
    );
    // Short axes: linear along them.
    let lin = |l: f64, p: f64| 0.5 + 0.25 * l - 3.0 * p;
    for (ls, ps) in [
        (&[2.0, 5.0][..], &[0.0, 0.2][..]),
        (&[2.0, 3.0, 5.0][..], &[0.0, 0.05, 0.2][..]),
    ] {
        let t = table(ls, ps, &lin, &lin);
        for (l, p) in [(2.0, 0.0), (2.6, 0.01), (4.0, 0.15), (5.0, 0.2)] {
            let (a, b) = t.coefficients_cubic(l, p);
            assert!(
                (a - lin(l, p)).abs() < 1e-12 && (b - lin(l, p)).abs() < 1e-12,
                "{ls:?} at {l}, {p}: {a}"
            );
        }
        assert_eq!(
            t.coefficients_cubic(1.0, 0.5),
            t.coefficients_cubic(2.0, 0.2)
        );
    }
}

/// DISCON's generator-torque rate limit (VS_MaxRat, 15 000 N·m/s on the NREL 5-MW): a lull from
/// 14 m/s to 10 m/s in 2 s brings the pitch under VS_Rgn3MP, where the torque law leaves region 3
/// (rated power) for the region 2½ line at a speed still near rated: without the limit the
/// command jumps (measured 357 kN·m/s). With it no call moves the torque by more than
/// VS_MaxRat·Δt and some calls are cut (counted); with it lifted (1e9 N·m/s) the same lull moves
/// the torque faster than 1.5 VS_MaxRat, so the limit is what held it. (A gust from 10.5 to
/// 14.5 m/s moves it at 13.4 kN·m/s: the rotor's inertia slows the speed the law follows.)
#[test]
fn the_generator_torques_rate_is_held_to_vs_maxrat() {
    let v = 14.0;
    let dt = 0.05;
    let base = nrel5mw::turbine();
    assert_eq!(base.controller.torque_max_rate_n_m_per_s, 15_000.0);
    let lin = LinearTurbine::at(base, v, 0.0).unwrap();
    let table = table(v);
    let steps = (200.0 / dt) as usize;
    let wind: Vec<f64> = (0..steps)
        .map(|k| {
            let t = k as f64 * dt;
            -4.0 * ((t - 100.0) / 2.0).clamp(0.0, 1.0)
        })
        .collect();
    let fastest = |turbine: &stochtower::rotor::controller::Turbine| {
        let sim = TimeDomainTurbine {
            turbine,
            table: &table,
            mode: mode(),
            coupled: &[],
            time_step_s: dt,
        };
        let rec = sim.simulate(&lin.steady, &wind, 0, &|| false).unwrap();
        let rate = rec
            .generator_torque_n_m
            .windows(2)
            .map(|w| (w[1] - w[0]).abs() / dt)
            .fold(0.0, f64::max);
        (rate, rec.torque_rate_limited_steps)
    };
    let (held, cut) = fastest(base);
    assert!(held <= 15_000.0 * (1.0 + 1e-12), "{held} N·m/s");
    assert!(cut > 0, "no call was cut");
    let mut free = base.clone();
    free.controller.torque_max_rate_n_m_per_s = 1e9;
    let (unheld, none) = fastest(&free);
    assert!(unheld > 1.5 * 15_000.0, "{unheld} N·m/s without the limit");
    assert_eq!(none, 0);
}

/// Three tower modes under the turbine in the loop, coupled through the hub (`monte-carlo`'s
/// superposed sections): the onshore tower's sizes — 0.32 Hz, 2.86 Hz with the hub moving
/// against the top (φ = −0.4), 9.2 Hz (φ = 0.15), 1 % damping each. Each oscillates about its
/// static deflection φ T̄/K̃ (to 1e-3). A wind of 0.02 m/s
/// amplitude at ω moves each η_n by the linear η_n/v = (φ_n/d_n) T_u / (1 + iω T_u Σ φ_m²/d_m)
/// (`coupled_receptances`), d_n = K̃_n − M̃_nω² + iωC̃_n, at the default Δt = 0.05 s: the third
/// mode's ωΔt is 2.9, past classical RK4's stability limit (2.83), so the step is cut into
/// `substeps()` = 6 and every mode's amplitude and phase is the linear one (3 %, 0.05 rad), at
/// the first mode's resonance, at 2.5 Hz and at the second's resonance (2.86 Hz), where the
/// rotor's damping through the hub's velocity is a tenth of the mode's: a wrong sign there
/// moves the amplitude by a fifth. The wind is linear between its
/// samples, which passes a sampled cosine's fundamental times sinc²(ωΔt/2) (0.95 at 2.5 Hz).
/// Measured: the ratios 0.998–0.999 at 2 rad/s, 0.991–0.996 at 2.5 and 2.86 Hz (the table's
/// partials against the BEM's derivatives, as on one mode; at the second mode's resonance
/// 0.992–0.995 for it, 1.17 with the hub's velocity of the coupled modes taken with the wrong
/// sign), the third mode's 0.977–0.985 there (its quasi-static response to the interpolant's
/// images at 2π/Δt ∓ ω, sampled back onto ω: −0.9 to −1.3 % by their sinc² weights); the
/// phases ≤ 0.002 rad. With one Runge–Kutta step per sample the records diverge.
#[test]
fn superposed_modes_in_the_loop_are_the_coupled_linear_modes() {
    let turbine = nrel5mw::turbine();
    let dt = 0.05;
    let mode_at = |f_hz: f64, participation: f64| {
        let mass = 4.4e5;
        let wn = 2.0 * std::f64::consts::PI * f_hz;
        TowerMode {
            modal_mass_kg: mass,
            modal_stiffness_n_per_m: mass * wn * wn,
            modal_damping_kg_per_s: 2.0 * 0.01 * mass * wn,
            participation,
            output: 1.0,
            steady_modal_force_n: 0.0,
        }
    };
    // The second mode's period is 7 samples, so that one wind drives it at resonance, where
    // the rotor's damping through the hub's velocity is a tenth of its damping.
    let modes = [
        mode_at(0.32, 1.0),
        mode_at(1.0 / (7.0 * dt), -0.4),
        mode_at(9.2, 0.15),
    ];
    let mut worst = (0.0_f64, 0.0_f64);
    for v in [10.0, 18.0] {
        let lin = LinearTurbine::at(turbine, v, 0.0).unwrap();
        let table = table(v);
        let sim = TimeDomainTurbine {
            turbine,
            table: &table,
            mode: modes[0],
            coupled: &modes[1..],
            time_step_s: dt,
        };
        assert_eq!(sim.substeps(), 6);
        // Whole periods of samples: 63, 8 and 7 steps (the second mode's resonance).
        for period_steps in [63usize, 8, 7] {
            let omega = 2.0 * std::f64::consts::PI / (period_steps as f64 * dt);
            let a = 0.02;
            let (steps, skip) = ((300.0 / dt) as usize, (200.0 / dt) as usize);
            let wind: Vec<f64> = (0..steps)
                .map(|k| a * (omega * k as f64 * dt).cos())
                .collect();
            let rec = sim.simulate(&lin.steady, &wind, skip, &|| false).unwrap();
            let held = ((omega * dt / 2.0).sin() / (omega * dt / 2.0)).powi(2);
            let want = lin.thrust_per_wind(omega) * held;
            let receptances = stochtower::rotor::response::coupled_receptances(&lin, &modes, omega);
            let series = [&rec.eta, &rec.coupled[0].eta, &rec.coupled[1].eta];
            // Each mode oscillates about its static deflection under the mean thrust (at
            // 0.02 m/s the second-order shift is 1e-6 of it).
            for (x, m) in series.iter().zip(&modes) {
                let mean = x.iter().sum::<f64>() / x.len() as f64;
                let at_rest =
                    m.participation * lin.steady.loads.thrust_n / m.modal_stiffness_n_per_m;
                assert!(
                    (mean / at_rest - 1.0).abs() < 1e-3,
                    "{v} m/s, ω {omega:.3}: mean {mean} against the static {at_rest}"
                );
            }
            for (n, (x, h)) in series.iter().zip(&receptances).enumerate() {
                let got = fundamental(x, dt, omega)
                    * Complex64::from_polar(1.0, -omega * skip as f64 * dt)
                    / a;
                let want = h * want;
                let (ratio, phase) = (got.norm() / want.norm(), (got / want).arg());
                worst = (worst.0.max((ratio - 1.0).abs()), worst.1.max(phase.abs()));
                assert!(
                    (ratio - 1.0).abs() < 0.03 && phase.abs() < 0.05,
                    "{v} m/s, ω {omega:.3}, mode {}: η/v {got} against the linear {want} (ratio {ratio}, phase {phase})",
                    n + 1
                );
            }
            assert_eq!(rec.off_table_steps, 0, "{v} m/s, ω {omega}");
        }
    }
    println!(
        "worst |ratio − 1| {:.4}, |phase| {:.4} rad",
        worst.0, worst.1
    );
}
