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
// compiling. Every arithmetic operation below mirrors `crate::dynamics::rk4` in the same order.

alias T = f32; // GEARWEAR-SUBST scalar
const WG: u32 = 64u; // GEARWEAR-SUBST workgroup
const LYAP: bool = true; // GEARWEAR-SUBST lyapunov

// Per-trajectory constants, prepared on the host in f64 and rounded once to T
// (`buffers::GpuTrajectory`).
struct Trajectory {
    load: T,      // F_m
    two_xi: T,    // 2 xi
    amp: T,       // f_h w^2
    backlash: T,  // b
    h: T,         // RK4 step T/S = 2 pi / (w S)
    half_h: T,    // h / 2
    sixth_h: T,   // h / 6
    x0: T,
    v0: T,
    table: u32,   // offset of this trajectory's stiffness table in `kbar` (state * (2S + 1))
    _pad0: u32,
    _pad1: u32,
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

// Right-hand side of v' for load-plus-excitation `ff` and stiffness `kk`: the backlash is a
// clamp, not a branch, so the SIMD lanes of a workgroup never diverge here.
fn accel(x: T, v: T, kk: T, ff: T, b: T, two_xi: T) -> T {
    return ff - two_xi * v - kk * (x - clamp(x, -b, b));
}

// f'(x) of the backlash: 1 outside the dead zone, 0 inside (a select, not a branch).
fn slope(x: T, b: T) -> T {
    return select(T(0.0), T(1.0), abs(x) > b);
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
    return T(e) * T(0.69314718055994530942) + T(2.0) * s * term;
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
    let two_xi = p.two_xi;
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
        var f0 = p.load + p.amp * forcing[0];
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
                let f1 = p.load + p.amp * forcing[j + 1u];
                let f2 = p.load + p.amp * forcing[j + 2u];

                // Stage 1 at (x, v), node 2m.
                let a1 = accel(x, v, k0, f0, b, two_xi);
                // Stage 2 at the midpoint, node 2m+1.
                let x2 = x + hh * v;
                let v2 = v + hh * a1;
                let a2 = accel(x2, v2, k1, f1, b, two_xi);
                // Stage 3 at the midpoint, node 2m+1.
                let x3 = x + hh * v2;
                let v3 = v + hh * a2;
                let a3 = accel(x3, v3, k1, f1, b, two_xi);
                // Stage 4 at the end, node 2m+2.
                let x4 = x + h * v3;
                let v4 = v + h * a3;
                let a4 = accel(x4, v4, k2, f2, b, two_xi);

                if (LYAP) {
                    let g1 = k0 * slope(x, b);
                    let g2 = k1 * slope(x2, b);
                    let g3 = k1 * slope(x3, b);
                    let g4 = k2 * slope(x4, b);
                    let e1 = -two_xi * dv - g1 * dx;
                    let dx2 = dx + hh * dv;
                    let dv2 = dv + hh * e1;
                    let e2 = -two_xi * dv2 - g2 * dx2;
                    let dx3 = dx + hh * dv2;
                    let dv3 = dv + hh * e2;
                    let e3 = -two_xi * dv3 - g3 * dx3;
                    let dx4 = dx + h * dv3;
                    let dv4 = dv + h * e3;
                    let e4 = -two_xi * dv4 - g4 * dx4;
                    dx = dx + h6 * (dv + T(2.0) * (dv2 + dv3) + dv4);
                    dv = dv + h6 * (e1 + T(2.0) * (e2 + e3) + e4);
                }

                x = x + h6 * (v + T(2.0) * (v2 + v3) + v4);
                v = v + h6 * (a1 + T(2.0) * (a2 + a3) + a4);
                k0 = k2;
                f0 = f2;
            }
        }

        // End of the period: tau = (period + 1) T.
        var tangent_bad = false;
        if (LYAP) {
            let norm = sqrt(dx * dx + dv * dv);
            tangent_bad = non_finite(norm) || !(norm > T(0.0));
            dx = dx / norm;
            dv = dv / norm;
            if (period >= d.transient) {
                log_sum = log_sum + ln_t(norm);
            }
        }
        if (non_finite(x) || non_finite(v) || !(abs(x) <= d.bound) || !(abs(v) <= d.bound)
            || tangent_bad || non_finite(log_sum)) {
            status = 1u;
            break;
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
