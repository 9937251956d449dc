// gearwear ensemble integrator: fixed-step RK4 of the nondimensional gear model
//
//   x'' + 2 xi x' + kbar(tau) f(x) = F_m + f_h w^2 cos(w tau + psi),  f(x) = x - clamp(x, -b, b)
//
// (physics.md §5). The state lives in registers. The phase is the integer step index: step m of
// a period uses the node tables at 2m, 2m+1, 2m+2; there is no time variable and no
// trigonometry in the loop. Lyapunov: the tangent (dx, dv) of d'' + 2 xi d' + kbar f'(x) d = 0
// is integrated by the same RK4 step beside the state and renormalised every period.
//
// One source for every variant: the host replaces the lines marked GEARWEAR-SUBST below
// before compiling (`backend::gpu::pipeline::shader_source`):
// - `T`, the scalar type (f32 or f64) and `FUSED` (madd fused in f64 only);
// - `LANES` trajectories per invocation and the vector aliases `V` (LANES x T), `VU`, `VF`,
//   `VI`, `VB`, plus `load_nodes`, the per-lane gather from the node table. With LANES = 1 the
//   aliases are scalars: one invocation per trajectory (what real GPUs get). On a CPU adapter
//   (lavapipe) each invocation is one SIMD lane and one RK4 step is a long dependency chain,
//   so LANES = 2 or 4 gives the core independent chains to overlap;
// - `WG`, the workgroup size, and `LYAP`, the tangent switch.
//
// Every arithmetic operation mirrors `crate::dynamics::rk4` (THE definition of one step) in
// the same order: `madd(a, b, c)` is `a * b + c` with two roundings in f32, the fused `fma`
// in f64 (lavapipe evaluates f64 `fma` as a multiply and an add; its f64 results equal an
// unfused RK4 bit for bit, see tests/gpu_agreement.rs; f32 matches the CPU bit for bit). Lane l of invocation g is trajectory slot g * LANES + l; buffers of per-trajectory
// values are lane-interleaved (`backend::gpu::buffers`).

alias T = f32; // GEARWEAR-SUBST scalar
const FUSED: bool = false; // GEARWEAR-SUBST fused
const LANES: u32 = 1u; // GEARWEAR-SUBST lanes
alias V = f32; // GEARWEAR-SUBST vector
alias VU = u32; // GEARWEAR-SUBST vector-u32
alias VF = f32; // GEARWEAR-SUBST vector-f32
alias VI = i32; // GEARWEAR-SUBST vector-i32
alias VB = bool; // GEARWEAR-SUBST vector-bool
const WG: u32 = 64u; // GEARWEAR-SUBST workgroup
const LYAP: bool = true; // GEARWEAR-SUBST lyapunov

// Per-trajectory constants, prepared on the host in f64 and rounded once to T
// (`rk4::StepParams::from_trajectory`, packed by `buffers::pack_trajectories`).
struct Trajectory {
    load: V,       // F_m
    neg_two_xi: V, // -(2 xi)
    fh_w2: V,      // f_h w^2
    backlash: V,   // b
    h: V,          // RK4 step T/S = 2 pi / (w S)
    half_h: V,     // h / 2
    sixth_h: V,    // h / 6
    x0: V,
    v0: V,
}

// Integration state kept on the device between dispatches.
struct State {
    x: V,
    v: V,
    dx: V,
    dv: V,
    log_sum: V,
    status: V, // 0 running, 1 diverged (sticky), 2 the adapter cut a loop short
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
    groups: u32,           // invocations with work (ceil(trajectories / LANES))
    series_len: u32,       // ssp * series_periods
    init: u32,             // 1 on the first dispatch of a batch: start from (x0, v0)
    bound: T,              // divergence bound on |x| and |v|
    tangent_tiny: T,       // a tangent with max(|dx|, |dv|) below this is rescaled ...
    tangent_big: T,        // ... by this power of two (rk4::tangent_scale_limits) ...
    tangent_ln_big: T,     // ... and ln of it leaves the period's ln n once per rescaling
}

// Marks a workgroup whose lanes use more than one stiffness table.
const MIXED: u32 = 0xffffffffu;

@group(0) @binding(0) var<uniform> d: Dispatch;
@group(0) @binding(1) var<storage, read> traj: array<Trajectory>;
// What step m of a period reads, one vec4 per step and stiffness state (state-major):
// (kbar, kbar, cos, cos) at nodes 2m+1 and 2m+2, node 2S being node 0; the cosine is the
// forcing phase cos(2 pi j / (2S) + psi). Node 2m comes from the previous step (carried), so
// one load per step serves the whole RK4 step: on a CPU adapter the loads, not the
// arithmetic, were the bottleneck.
@group(0) @binding(2) var<storage, read> nodes: array<vec4<T>>;
@group(0) @binding(3) var<storage, read_write> state: array<State>;
@group(0) @binding(4) var<storage, read_write> poincare: array<V>;
@group(0) @binding(5) var<storage, read_write> series: array<V>;
// Offset of each lane's node table in `nodes` (state * S).
@group(0) @binding(6) var<storage, read> tables: array<VU>;
// Per workgroup: the table offset when every lane of the workgroup shares it, else MIXED.
// With one table the loads are uniform across the SIMD lanes (no gather).
@group(0) @binding(7) var<storage, read> workgroup_table: array<u32>;

fn madd(a: V, b: V, c: V) -> V {
    if (FUSED) {
        return fma(a, b, c);
    }
    return a * b + c;
}

// 2 s + t as (s + s) + t (as `rk4::twice_plus`; exact doubling, one rounding).
fn twice_plus(s: V, t: V) -> V {
    return (s + s) + t;
}

// kbar and cos at nodes 2m+1 (k1, c1) and 2m+2 (k2, c2), one value per lane.
struct StepNodes {
    k1: V,
    k2: V,
    c1: V,
    c2: V,
}

// The per-lane gather of nodes[base + m] (generated for LANES by the host).
fn load_nodes(base: VU, m: u32) -> StepNodes {
    let n = nodes[base + m]; return StepNodes(n.x, n.y, n.z, n.w); // GEARWEAR-SUBST load_nodes
}

// The same node for every lane (a workgroup on one stiffness state: one address, no gather).
fn shared_nodes(uni: u32, m: u32) -> StepNodes {
    let n = nodes[uni + m];
    return StepNodes(V(n.x), V(n.y), V(n.z), V(n.w));
}

// The backlash (dead zone) f(x) = x - min(max(x, -b), b), as `rk4::dead_zone`; selects, not
// branches, so the SIMD lanes never diverge here.
fn dead_zone(x: V, b: V) -> V {
    let nb = -b;
    let lo = select(nb, x, x > nb);
    let c = select(b, lo, lo < b);
    return x - c;
}

// x'' = g - 2 xi v - kbar f(x) at one stage, `g = F_m + f_h w^2 cos` (as `rk4::accel`).
fn accel(f: V, v: V, g: V, k: V, nc2: V) -> V {
    return madd(-k, f, madd(nc2, v, g));
}

// Tangent: dv' = -2 xi dv - kbar f'(x) dx, f'(x) = (f(x) != 0) (as `rk4::tangent_accel`).
fn tangent_accel(f: V, dx: V, dv: V, k: V, nc2: V) -> V {
    let ks = select(V(0.0), k, f != V(0.0));
    return madd(-ks, dx, nc2 * dv);
}

// True where `x` is NaN or infinite (read from the exponent bits, which fast-math cannot fold).
fn non_finite(x: V) -> VB {
    return (bitcast<VU>(VF(x)) & VU(0x7f800000u)) == VU(0x7f800000u);
}

// Natural logarithm by exponent extraction and the atanh series, because Vulkan's Log has no
// 64-bit form: n = m 2^e with m in [sqrt(1/2), sqrt(2)], ln n = e ln 2 + 2 atanh(s),
// s = (m - 1)/(m + 1), |s| <= 0.172: thirteen odd terms reach 1e-17 relative. The exponent is
// read from f32(n) (a norm outside f32's range is caught as non-finite by the caller) and 2^-e
// is built exactly from its bits. The same code in f32 and f64.
fn ln_t(n: V) -> V {
    let bits = bitcast<VU>(VF(n));
    let e0 = clamp((bits >> VU(23u)) & VU(0xffu), VU(1u), VU(253u));
    let scale = V(bitcast<VF>((VU(254u) - e0) << VU(23u))); // 2^(127 - e0)
    let m0 = n * scale;
    let big = m0 > V(1.41421356237309504880);
    let m = select(m0, m0 * V(0.5), big);
    let fe = V(bitcast<VI>(e0)) - V(127.0) + select(V(0.0), V(1.0), big);
    let s = (m - V(1.0)) / (m + V(1.0));
    let s2 = s * s;
    var term = V(1.0) / V(25.0);
    term = V(1.0) / V(23.0) + s2 * term;
    term = V(1.0) / V(21.0) + s2 * term;
    term = V(1.0) / V(19.0) + s2 * term;
    term = V(1.0) / V(17.0) + s2 * term;
    term = V(1.0) / V(15.0) + s2 * term;
    term = V(1.0) / V(13.0) + s2 * term;
    term = V(1.0) / V(11.0) + s2 * term;
    term = V(1.0) / V(9.0) + s2 * term;
    term = V(1.0) / V(7.0) + s2 * term;
    term = V(1.0) / V(5.0) + s2 * term;
    term = V(1.0) / V(3.0) + s2 * term;
    term = V(1.0) + s2 * term;
    // ln 2 split (Cody-Waite): fe * LN2_HI is exact in f32 and f64 for |fe| <= 127.
    return fe * V(0.693145751953125) + (fe * V(1.4286068203094172321e-6) + V(2.0) * s * term);
}

// Integrate invocation `g` from `d.period_begin` to `d.period_end`. `shared_table` selects
// the node loads: with `true` every lane reads `nodes[uni + m]` (one address for the whole
// workgroup), with `false` each lane gathers from its own table `base`. The two calls below
// pass a constant, so the compiler builds two specialised loops.
fn integrate(g: u32, base: VU, uni: u32, shared_table: bool) {
    let p = traj[g];
    var st: State;
    if (d.init != 0u) {
        st = State(p.x0, p.v0, V(1.0), V(0.0), V(0.0), V(0.0));
    } else {
        st = state[g];
    }
    var x = st.x;
    var v = st.v;
    var dx = st.dx;
    var dv = st.dv;
    var log_sum = st.log_sum;
    var status = st.status;
    if (all(status != V(0.0))) {
        return;
    }
    let b = p.backlash;
    let nc2 = p.neg_two_xi;
    let h = p.h;
    let hh = p.half_h;
    let h6 = p.sixth_h;
    let s_steps = d.steps;

    // Loops of a software adapter may be cut short (llvmpipe stops every loop of a shader
    // after 65535 iterations in all); the host keeps dispatches far below that, and these
    // counters prove that every step and period of the dispatch ran (status 2 otherwise).
    var period = d.period_begin;
    var all_diverged = false;
    var truncated = false;
    for (; period < d.period_end; period = period + 1u) {
        var steps_done = 0u;
        let in_series = d.series_ssp != 0u && period >= d.series_first;
        let stride = select(s_steps, d.series_stride, in_series);
        let series_base = g * d.series_len + (period - d.series_first) * d.series_ssp;
        // Node 0 = node 2S, the second node of the period's last step.
        var last: StepNodes;
        if (shared_table) {
            last = shared_nodes(uni, s_steps - 1u);
        } else {
            last = load_nodes(base, s_steps - 1u);
        }
        var k0 = last.k2;
        var g0 = madd(p.fh_w2, last.c2, p.load);
        var sample = 0u;
        var rescales = V(0.0);
        for (var block = 0u; block < s_steps; block = block + stride) {
            if (in_series) {
                series[series_base + sample] = x;
                sample = sample + 1u;
            }
            for (var m = block; m < block + stride; m = m + 1u) {
                var nd: StepNodes;
                if (shared_table) {
                    nd = shared_nodes(uni, m);
                } else {
                    nd = load_nodes(base, m);
                }
                let k1 = nd.k1;
                let k2 = nd.k2;
                let g1 = madd(p.fh_w2, nd.c1, p.load);
                let g2 = madd(p.fh_w2, nd.c2, p.load);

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
                    let sdx = twice_plus(dv2 + dv3, dv) + dv4;
                    let sdv = twice_plus(da2 + da3, da1) + da4;
                    dx = madd(h6, sdx, dx);
                    dv = madd(h6, sdv, dv);
                    // rk4::tangent_rescale after every 8th step of the period: keeps a fast-
                    // decaying tangent out of the subnormal range; exact (a power of two).
                    if (m % 8u == 7u) {
                        let small = max(abs(dx), abs(dv)) < V(d.tangent_tiny);
                        dx = select(dx, dx * V(d.tangent_big), small);
                        dv = select(dv, dv * V(d.tangent_big), small);
                        rescales = rescales + select(V(0.0), V(1.0), small);
                    }
                }

                let sx = twice_plus(v2 + v3, v) + v4;
                let sv = twice_plus(a2 + a3, a1) + a4;
                x = madd(h6, sx, x);
                v = madd(h6, sv, v);
                k0 = k2;
                g0 = g2;
                steps_done = steps_done + 1u;
            }
        }
        if (steps_done != s_steps) {
            truncated = true;
            break;
        }

        // End of the period, tau = (period + 1) T: divergence first, then the tangent's
        // renormalisation (the order of `backend::cpu`). A lane that diverged stays marked;
        // its values are garbage from here on and the host returns zeros for it.
        var bad = non_finite(x) | non_finite(v) | !(abs(x) <= V(d.bound)) | !(abs(v) <= V(d.bound));
        if (LYAP) {
            let norm = sqrt(madd(dx, dx, dv * dv));
            bad = bad | non_finite(norm) | !(norm > V(0.0));
            dx = dx / norm;
            dv = dv / norm;
            if (period >= d.transient) {
                // rk4::tangent_log_norm: ln(n) exactly when never rescaled (x - 0 = x).
                log_sum = log_sum + (ln_t(norm) - rescales * V(d.tangent_ln_big));
            }
        }
        status = select(status, V(1.0), bad);
        if (all(status != V(0.0))) {
            all_diverged = true;
            break;
        }
        if (period >= d.poincare_first) {
            let k = (g * d.poincare_points + (period - d.poincare_first)) * 2u;
            poincare[k] = x;
            poincare[k + 1u] = v;
        }
    }
    if (truncated || (period < d.period_end && !all_diverged)) {
        status = V(2.0);
    }
    state[g] = State(x, v, dx, dv, log_sum, status);
}

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(workgroup_id) wid: vec3<u32>) {
    let g = gid.x;
    if (g >= d.groups) {
        return;
    }
    let uni = workgroup_table[wid.x];
    if (uni != MIXED) {
        integrate(g, tables[g], uni, true);
    } else {
        integrate(g, tables[g], 0u, false);
    }
}
