//! Reproduces the paper's Figure 5 for the PUMA 260: the size N of the discrete C-space against
//! the maximal Cartesian movement Δx_max for the uniform, heuristic and optimal discretization
//! (section 2.2).
//!
//! `cargo run --release -p mgp-tests --bin discretization-table [-- --json]`
//!
//! Setup:
//! - robot: `mgp_core::models::puma260()` (MEAM 520 DH and joint limits of `robot-params.toml`);
//! - tool: the 4.75 in (0.12065 m) pen of `puma260.m` (its d6 of 7.25 in minus the 2.5 in
//!   flange), so r_S,d = 0.12065 m, the TCP at its tip;
//! - l_i: `Reach` (stretched-arm bound from each joint axis to the farthest tool point);
//! - uniform: Δq_i = c with c = 2·asin(Δx_max / (2·max_i l_i)), so that the worst joint's
//!   Cartesian motion equals Δx_max;
//! - heuristic: what a user balancing arm against wrist would choose: one step for the three
//!   arm joints, set by the worst of them (2·asin(Δx_max / (2·max_{i≤3} l_i))), and one for the
//!   three wrist joints (2·asin(Δx_max / (2·max_{i≥4} l_i)));
//! - optimal: Δq_i = 2·asin(Δx_max / (2·l_i)).

use mgp_core::discretization::{Discretization, Reach};
use mgp_core::math::{Iso3, Real};
use mgp_core::models;

const DX_MM: [Real; 6] = [1.0, 2.0, 5.0, 10.0, 20.0, 50.0];
/// The pen of `puma260.m`: 7.25 in − 2.5 in.
const TOOL_M: Real = 4.75 * 0.0254;

fn step(l: Real, dx: Real) -> Real {
    if 2.0 * l <= dx {
        core::f64::consts::PI
    } else {
        2.0 * (dx / (2.0 * l)).asin()
    }
}

fn main() {
    let json = std::env::args().any(|a| a == "--json");
    let arm = models::puma260()
        .with_tool(Iso3::translation(0.0, 0.0, TOOL_M))
        .expect("finite tool");
    let chain = arm.chain();
    let reach = Reach::new(chain, TOOL_M).expect("valid chain");
    let l: Vec<Real> = (0..6)
        .map(|i| reach.joint_reach(i).expect("joint"))
        .collect();
    let mut rows = Vec::new();
    for &dx_mm in &DX_MM {
        let dx = dx_mm * 1e-3;
        let c = Discretization::uniform_step_for(&reach, dx).expect("dx > 0");
        let uniform = Discretization::uniform(chain, c).expect("c > 0");
        let arm_l = l[..3].iter().copied().fold(0.0, Real::max);
        let wrist_l = l[3..].iter().copied().fold(0.0, Real::max);
        let h: Vec<Real> = (0..6)
            .map(|i| {
                if i < 3 {
                    step(arm_l, dx)
                } else {
                    step(wrist_l, dx)
                }
            })
            .collect();
        let heuristic = Discretization::heuristic(chain, &h).expect("steps > 0");
        let optimal = Discretization::optimal(chain, &reach, dx).expect("dx > 0");
        rows.push((dx_mm, uniform, heuristic, optimal));
    }
    if json {
        let body: Vec<String> = rows
            .iter()
            .map(|(dx, u, h, o)| {
                format!(
                    "{{\"dx_mm\":{dx},\"log10_n_uniform\":{:.4},\"log10_n_heuristic\":{:.4},\"log10_n_optimal\":{:.4}}}",
                    u.log10_size(),
                    h.log10_size(),
                    o.log10_size()
                )
            })
            .collect();
        println!("{{\"rows\":[{}]}}", body.join(","));
        return;
    }
    println!(
        "PUMA 260 with a {:.1} mm tool (r_S,d); joint ranges (deg):",
        TOOL_M * 1e3
    );
    for (i, j) in chain.joints().iter().enumerate() {
        println!(
            "  joint {}: {:7.1} .. {:6.1}   l_{} = {:.4} m",
            i + 1,
            j.min.to_degrees(),
            j.max.to_degrees(),
            i + 1,
            l[i]
        );
    }
    println!();
    println!(
        "{:>8} | {:>10} {:>10} {:>10} | {:>12} | optimal N_i",
        "dx [mm]", "log10 N_u", "log10 N_h", "log10 N_o", "N_u / N_o"
    );
    for (dx, u, h, o) in &rows {
        println!(
            "{:>8} | {:>10.3} {:>10.3} {:>10.3} | {:>12.1} | {:?}",
            dx,
            u.log10_size(),
            h.log10_size(),
            o.log10_size(),
            10f64.powf(u.log10_size() - o.log10_size()),
            o.intervals()
        );
    }
    println!();
    println!(
        "Paper (Figure 5): the optimal C-space is about 100 times smaller than the uniform one."
    );
}
