//! `gearwear wear --dynamic` over a `[duty_cycle]` (issue 22): the wear–dynamics loop with
//! every bin solved at every step ([`gearwear::wear::dynamic::duty`]), its text and files
//! ([`gearwear::report::duty_dynamic_out`]).

use gearwear::wear::dynamic::duty::{self, DutyDynamicResult};
use gearwear::wear::dynamic::{class_label, DynamicWearSpec};

/// Run it and print or write what `args` asks for.
pub fn run(
    args: &super::wear::Args,
    config: &gearwear::config::Config,
    spec: &DynamicWearSpec,
) -> anyhow::Result<()> {
    let r = duty::run_spec(
        config,
        spec,
        args.equivalent_torque,
        &gearwear::backend::CpuBackend::new(),
    )?;
    if let Some(dir) = &args.out {
        gearwear::report::duty_dynamic_out::write(dir, &r)?;
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&r)?);
        return Ok(());
    }
    print_text(&r);
    if let Some(dir) = &args.out {
        println!(
            "  wrote duty_cycle_steps.csv, duty_cycle_transitions.csv, profiles.csv, \
             regime_map.svg/.png and dynamic_wear.json to {}",
            dir.display()
        );
    }
    Ok(())
}

fn print_text(r: &DutyDynamicResult) {
    let p = &r.parameters;
    let mode = match r.mode {
        gearwear::config::DutyCycleMode::Mixed => "mixed (bins interleaved finely)".to_string(),
        gearwear::config::DutyCycleMode::Sequence => {
            format!("sequence (bins in order, repeated {} times)", r.repeat)
        }
    };
    println!(
        "Dynamic wear loop over a duty cycle, {mode}: k_w = {:.6e} m^2/N, {:e} cycles; \
         [operating] F_m = {}, w_h = {} (each bin at F_m T_i / T, w_h n_i / n)",
        r.wear_coefficient_m2_per_n, r.cycles, p.load, p.omega
    );
    println!(
        "    bin  torque N m  speed rpm  share    F_m      w_h      share of wear  final class     DF      loss   transitions"
    );
    for (i, b) in r.bins.iter().enumerate() {
        println!(
            "    {:<3}  {:<10.4}  {:<9.4}  {:<7.4}  {:<7.4}  {:<7.4}  {:<13.4}  {:<14}  {:<6.3}  {:<5.3}  {}",
            i + 1,
            b.torque_nm,
            b.driven_speed_rpm,
            b.share,
            b.load,
            b.omega,
            b.wear_share,
            b.final_class,
            b.final_dynamic_factor,
            b.final_contact_loss_fraction,
            b.transitions
                .iter()
                .map(|t| format!(
                    "{} -> {} [{:.4e}, {:.4e}]{}",
                    t.from,
                    t.to,
                    t.cycles_low,
                    t.cycles_high,
                    if t.multistable {
                        format!(" (multistable band, {} switches)", t.switches)
                    } else {
                        String::new()
                    }
                ))
                .collect::<Vec<_>>()
                .join("; ")
        );
    }
    let last = r.bins[0].steps.last().expect("a final profile");
    println!(
        "  final profile: largest depth {:.3} µm, stiffness loss {:.4} %",
        last.max_wear_depth_um, last.stiffness_reduction_percent
    );
    let Some(ad) = &r.adaptive else {
        println!(
            "  uniform blocks: {} of {:e} cycles ({} ensemble solves of the bins)",
            r.uniform_blocks.unwrap_or(0),
            r.cycles / r.uniform_blocks.unwrap_or(1) as f64,
            r.run.stats.evaluations
        );
        return;
    };
    let st = &ad.stats;
    println!(
        "  adaptive steps: --wear-tol {} (floor sum share_i F_m,i l = {:.3} um): {} accepted, \
         {} rejected, {} ensemble solves of the bins ({} locating transitions)",
        ad.wear_tol,
        ad.deflection_floor_um,
        st.accepted,
        st.rejected,
        st.evaluations,
        st.bisection_evaluations
    );
    if let Some(c) = &ad.check {
        println!(
            "  check at --wear-tol {}: {} accepted, profiles differ by {:.3} um ({:.2} %), regimes {}",
            c.wear_tol,
            c.accepted_steps,
            c.profile_max_difference_um,
            100.0 * c.profile_relative_difference,
            if c.regimes_match { "the same" } else { "differ" }
        );
    }
    println!("  {}", ad.verdict);
    if let Some(e) = &r.equivalent {
        let s = e.steps.last().expect("a final profile");
        println!(
            "  equivalent single torque {:.4} N m (F_m {:.4}; quasi-static largest depth \
             matched to {:.1e}): ends {} (DF {:.3})",
            e.equivalent.torque_nm,
            e.load,
            e.equivalent.relative_mismatch.abs(),
            class_label(&s.class, s.period),
            s.dynamic_factor
        );
        println!("  {}", e.statement);
    }
}

/// `wear --dynamic --scenarios N` over a `[duty_cycle]`: a spectrum ensemble
/// ([`gearwear::wear::scenarios::spectrum`]) into `--out`.
pub fn run_scenarios(
    args: &super::wear::Args,
    config: &gearwear::config::Config,
    spec: &DynamicWearSpec,
    n: usize,
) -> anyhow::Result<()> {
    use gearwear::wear::scenarios::spectrum::{self, SpectrumSampling, SpectrumScenarioSpec};
    let a = &args.dyn_args;
    for (set, what) in [
        (a.backend != "cpu", "--backend other than cpu"),
        (a.precision.is_some(), "--precision"),
        (
            a.resume,
            "--resume (a spectrum ensemble writes no checkpoint)",
        ),
        (args.equivalent_torque, "--equivalent-torque"),
        (
            a.shard.is_some() || a.shard_count.is_some(),
            "--shard / --shard-count",
        ),
    ] {
        if set {
            anyhow::bail!(
                "not yet: {what} with --scenarios over a [duty_cycle] (its scenarios run in \
                 parallel on the CPU, docs/duty_cycle.md)"
            );
        }
    }
    let ss = SpectrumScenarioSpec {
        scenarios: n,
        seed: a.seed,
        sampling: SpectrumSampling::parse(&a.samples, "--sample")?,
        dynamic_factor_threshold: a.dynamic_factor_threshold,
    };
    let dir = args.out.as_ref().expect("clap requires --out");
    let r = spectrum::run_to_dir(
        config,
        spec,
        &ss,
        &gearwear::backend::CpuBackend::new(),
        dir,
        args.force,
    )?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&r)?);
        return Ok(());
    }
    println!(
        "Spectrum scenario ensemble: {} scenarios (seed {}), {:e} cycles, samples: {}",
        r.spec.scenarios,
        r.spec.seed,
        r.cycles,
        if r.samples.is_empty() {
            "none".to_string()
        } else {
            r.samples.join(", ")
        }
    );
    println!("    bin  torque N m  speed rpm  share    P(non-periodic)  P(contact loss)  P(DF > {}) at the end", r.spec.dynamic_factor_threshold);
    for (i, b) in r.bins.iter().enumerate() {
        let g = b.grid.last().expect("a grid point");
        println!(
            "    {:<3}  {:<10.4}  {:<9.4}  {:<7.4}  {:<15.3}  {:<15.3}  {:.3}",
            i + 1,
            b.torque_nm,
            b.driven_speed_rpm,
            b.share,
            g.non_periodic,
            g.contact_loss,
            g.dynamic_factor_exceeded
        );
    }
    println!(
        "  wrote {} to {}",
        spectrum::FILES.join(", "),
        dir.display()
    );
    Ok(())
}
