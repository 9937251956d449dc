// gearwear ensemble integrator: fixed-step RK4 of the nondimensional gear model
//
//   x'' + 2 xi x' + kbar(tau) f(x) = F_m + f_h w^2 cos(w tau + psi),  f(x) = x - clamp(x, -b, b)
//
// (physics.md §5), one invocation per trajectory, the state in registers. The phase is the
// integer step index: step n (n = step within the period) uses the node tables at 2n, 2n+1,
// 2n+2; there is no time variable and no trigonometry in the loop. Lyapunov: the tangent
// (dx, dv) of d'' + 2 xi d' + kbar f'(x) d = 0 is integrated by the same RK4 step beside the
// state, renormalised at the end of every period.
//
// One source for both precisions: the host replaces the three `const`/`alias` lines marked
// GEARWEAR-SUBST below (the scalar type, the workgroup size and the Lyapunov switch) before
// compiling. Every arithmetic operation below mirrors `crate::dynamics::rk4` (THE definition
// of one step) in the same order: `madd(a, b, c)` is `a * b + c` with two roundings in f32 and
// the fused, singly rounded `fma` in f64.

alias T = f32; // GEARWEAR-SUBST scalar
const WG: u32 = 64u; // GEARWEAR-SUBST workgroup
const LYAP: bool = true; // GEARWEAR-SUBST lyapunov
const FUSED: bool = false; // GEARWEAR-SUBST fused

fn madd(a: T, b: T, c: T) -> T {
    if (FUSED) {
        return fma(a, b, c);
    }
    return a * b + c;
}

// Per-trajectory constants, prepared on the host in f64 and rounded once to T
// (`rk4::StepParams::from_trajectory`, packed by `buffers::pack_trajectories`).
struct Trajectory {
    load: T,      // F_m
    neg_two_xi: T, // -(2 xi)
    fh_w2: T,     // f_h w^2
    backlash: T,  // b
    h: T,         // RK4 step T/S = 2 pi / (w S)
    half_h: T,    // h / 2
    sixth_h: T,   // h / 6
    x0: T,
    v0: T,
    table: u32,   // offset of this trajectory's stiffness table in `kbar` (state * (2S + 1))
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
}

// Integration state kept on the GPU between dispatches.
struct State {
    x: T,
    v: T,
    dx: T,
    dv: T,
    log_sum: T,
    status: u32, // 0 running, 1 diverged
}

// What one dispatch does (rewritten by the host before every submission).
struct Dispatch {
    period_begin: u32,     // first global period of this dispatch
    period_end: u32,       // one past the last
    transient: u32,        // periods before Lyapunov sums start
    poincare_first: u32,   // periods - poincare_points
    poincare_points: u32,
    series_first: u32,     // periods - series_periods
    series_ssp: u32,       // samples per period (0: no series)
    series_stride: u32,    // S / ssp steps between samples (S when no series)
    steps: u32,            // S
    n: u32,                // trajectories in this batch
    series_len: u32,       // ssp * series_periods
    init: u32,             // 1 on the first dispatch of a batch: start from (x0, v0)
    bound: T,              // divergence bound on |x| and |v|
}

@group(0) @binding(0) var<uniform> d: Dispatch;
@group(0) @binding(1) var<storage, read> traj: array<Trajectory>;
// kbar at the 2S + 1 nodes (node 2S repeats node 0) of every stiffness state, state-major.
@group(0) @binding(2) var<storage, read> kbar: array<T>;
// cos(2 pi j / (2S) + psi) at the same 2S + 1 nodes.
@group(0) @binding(3) var<storage, read> forcing: array<T>;
@group(0) @binding(4) var<storage, read_write> state: array<State>;
@group(0) @binding(5) var<storage, read_write> poincare: array<T>;
@group(0) @binding(6) var<storage, read_write> series: array<T>;

// The backlash (dead zone) f(x) = x - min(max(x, -b), b), as `rk4::dead_zone`; a select, not
// a branch, so the SIMD lanes of a workgroup never diverge here.
fn dead_zone(x: T, b: T) -> T {
    let nb = -b;
    let lo = select(nb, x, x > nb);
    let c = select(b, lo, lo < b);
    return x - c;
}

// x'' = g - 2 xi v - kbar f(x) at one stage, `g = F_m + f_h w^2 cos` (as `rk4::accel`).
fn accel(f: T, v: T, g: T, k: T, nc2: T) -> T {
    return madd(-k, f, madd(nc2, v, g));
}

// Tangent: dv' = -2 xi dv - kbar f'(x) dx, f'(x) = (f(x) != 0) (as `rk4::tangent_accel`).
fn tangent_accel(f: T, dx: T, dv: T, k: T, nc2: T) -> T {
    let ks = select(T(0.0), k, f != T(0.0));
    return madd(-ks, dx, nc2 * dv);
}

// True when `x` is NaN or infinite (checked on the exponent bits, which fast-math cannot fold).
fn non_finite(x: T) -> bool {
    return (bitcast<u32>(f32(x)) & 0x7f800000u) == 0x7f800000u;
}

// Natural logarithm by exponent extraction and the atanh series, because Vulkan's Log has no
// 64-bit form: n = m 2^e with m in [sqrt(1/2), sqrt(2)], ln n = e ln 2 + 2 atanh(s),
// s = (m - 1)/(m + 1), |s| <= 0.172: thirteen odd terms reach 1e-17 relative. The exponent is
// read from f32(n) (the tangent's growth over one period is far inside f32's range; a norm
// outside it is caught as non-finite by the caller) and 2^-e is built exactly from its bits.
// Same code in f32 and f64.
fn ln_t(n: T) -> T {
    let bits = bitcast<u32>(f32(n));
    var e = i32((bits >> 23u) & 0xffu) - 127;
    e = clamp(e, -126, 126);
    let scale = bitcast<f32>(u32(127 - e) << 23u);
    var m = n * T(scale);
    if (m > T(1.41421356237309504880)) {
        m = m * T(0.5);
        e = e + 1;
    }
    let s = (m - T(1.0)) / (m + T(1.0));
    let s2 = s * s;
    var term = T(1.0) / T(25.0);
    term = T(1.0) / T(23.0) + s2 * term;
    term = T(1.0) / T(21.0) + s2 * term;
    term = T(1.0) / T(19.0) + s2 * term;
    term = T(1.0) / T(17.0) + s2 * term;
    term = T(1.0) / T(15.0) + s2 * term;
    term = T(1.0) / T(13.0) + s2 * term;
    term = T(1.0) / T(11.0) + s2 * term;
    term = T(1.0) / T(9.0) + s2 * term;
    term = T(1.0) / T(7.0) + s2 * term;
    term = T(1.0) / T(5.0) + s2 * term;
    term = T(1.0) / T(3.0) + s2 * term;
    term = T(1.0) + s2 * term;
    // ln 2 split (Cody-Waite): e * LN2_HI is exact in f32 and f64 for |e| <= 127.
    let fe = T(e);
    return fe * T(0.693145751953125) + (fe * T(1.4286068203094172321e-6) + T(2.0) * s * term);
}

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= d.n) {
        return;
    }
    let p = traj[i];
    var st: State;
    if (d.init != 0u) {
        st = State(p.x0, p.v0, T(1.0), T(0.0), T(0.0), 0u);
    } else {
        st = state[i];
    }
    if (st.status != 0u) {
        return;
    }
    var x = st.x;
    var v = st.v;
    var dx = st.dx;
    var dv = st.dv;
    var log_sum = st.log_sum;
    var status = 0u;
    let b = p.backlash;
    let nc2 = p.neg_two_xi;
    let h = p.h;
    let hh = p.half_h;
    let h6 = p.sixth_h;
    let base = p.table;
    let s_steps = d.steps;

    for (var period = d.period_begin; period < d.period_end; period = period + 1u) {
        let in_series = d.series_ssp != 0u && period >= d.series_first;
        let stride = select(s_steps, d.series_stride, in_series);
        let series_base = i * d.series_len + (period - d.series_first) * d.series_ssp;
        var k0 = kbar[base];
        var g0 = madd(p.fh_w2, forcing[0], p.load);
        var sample = 0u;
        for (var block = 0u; block < s_steps; block = block + stride) {
            if (in_series) {
                series[series_base + sample] = x;
                sample = sample + 1u;
            }
            for (var m = block; m < block + stride; m = m + 1u) {
                let j = 2u * m;
                let k1 = kbar[base + j + 1u];
                let k2 = kbar[base + j + 2u];
                let g1 = madd(p.fh_w2, forcing[j + 1u], p.load);
                let g2 = madd(p.fh_w2, forcing[j + 2u], p.load);

                // Stage 1 at (x, v), node 2m.
                let f1 = dead_zone(x, b);
                let a1 = accel(f1, v, g0, k0, nc2);
                // Stages 2 and 3 at the midpoint, node 2m+1.
                let x2 = madd(hh, v, x);
                let v2 = madd(hh, a1, v);
                let f2 = dead_zone(x2, b);
                let a2 = accel(f2, v2, g1, k1, nc2);
                let x3 = madd(hh, v2, x);
                let v3 = madd(hh, a2, v);
                let f3 = dead_zone(x3, b);
                let a3 = accel(f3, v3, g1, k1, nc2);
                // Stage 4 at the end, node 2m+2.
                let x4 = madd(h, v3, x);
                let v4 = madd(h, a3, v);
                let f4 = dead_zone(x4, b);
                let a4 = accel(f4, v4, g2, k2, nc2);

                if (LYAP) {
                    let da1 = tangent_accel(f1, dx, dv, k0, nc2);
                    let dx2 = madd(hh, dv, dx);
                    let dv2 = madd(hh, da1, dv);
                    let da2 = tangent_accel(f2, dx2, dv2, k1, nc2);
                    let dx3 = madd(hh, dv2, dx);
                    let dv3 = madd(hh, da2, dv);
                    let da3 = tangent_accel(f3, dx3, dv3, k1, nc2);
                    let dx4 = madd(h, dv3, dx);
                    let dv4 = madd(h, da3, dv);
                    let da4 = tangent_accel(f4, dx4, dv4, k2, nc2);
                    let sdx = madd(T(2.0), dv2 + dv3, dv) + dv4;
                    let sdv = madd(T(2.0), da2 + da3, da1) + da4;
                    dx = madd(h6, sdx, dx);
                    dv = madd(h6, sdv, dv);
                }

                let sx = madd(T(2.0), v2 + v3, v) + v4;
                let sv = madd(T(2.0), a2 + a3, a1) + a4;
                x = madd(h6, sx, x);
                v = madd(h6, sv, v);
                k0 = k2;
                g0 = g2;
            }
        }

        // End of the period, tau = (period + 1) T: divergence first, then the tangent's
        // renormalisation (the order of `backend::cpu`).
        if (non_finite(x) || non_finite(v) || !(abs(x) <= d.bound) || !(abs(v) <= d.bound)) {
            status = 1u;
            break;
        }
        if (LYAP) {
            let norm = sqrt(madd(dx, dx, dv * dv));
            if (non_finite(norm) || !(norm > T(0.0))) {
                status = 1u;
                break;
            }
            dx = dx / norm;
            dv = dv / norm;
            if (period >= d.transient) {
                log_sum = log_sum + ln_t(norm);
            }
        }
        if (period >= d.poincare_first) {
            let k = (i * d.poincare_points + (period - d.poincare_first)) * 2u;
            poincare[k] = x;
            poincare[k + 1u] = v;
        }
    }
    if (status != 0u) {
        state[i] = State(T(0.0), T(0.0), T(0.0), T(0.0), T(0.0), 1u);
    } else {
        state[i] = State(x, v, dx, dv, log_sum, 0u);
    }
}
