// gearwear ensemble driver: fixed-step RK4 of any model, with the per-period recording of
// `backend::cpu::driver` (Poincaré points, series, Lyapunov renormalisation, divergence).
//
// A shader is three parts, concatenated by the host (`backend::gpu::pipeline::shader_source`):
// Series samples (the window of the last series_periods periods) are stored when the series is
// kept (series_len != 0) and always reduced to the per-trajectory statistics (`Stats`).
// 1. a generated header (`backend::gpu::layout`): the scalar and vector aliases, the model's
//    structs (state `S`, `Consts`, `Phase`), the `Trajectory`, `DevState` and `Dispatch` records
//    and the component-wise state helpers, all from the Rust model's field lists, so the host
//    packers and the shader share one source; WGSL has no generics over types or lane counts,
//    which is the only reason this part is generated;
// 2. the model part (`shaders/models/*.wgsl`): `rhs` and `tangent`, the physics;
// 3. this driver, the same for every model.
// Switches are pipeline-overridable constants (`LYAP`, `FUSED`, `WG`).
//
// The state lives in registers. The phase is the integer step index: step m of a period uses
// the phase channels at nodes 2m, 2m+1, 2m+2; there is no time variable and no trigonometry in
// the loop. Lyapunov: the tangent of the model is integrated by the same RK4 step beside the
// state and renormalised every period.
//
// Every arithmetic operation mirrors `crate::dynamics::rk4::rk4_step` (THE definition of one
// step) in the same order: `madd(a, b, c)` is `a * b + c` with two roundings in f32, the fused
// `fma` in f64 (lavapipe evaluates f64 `fma` as a multiply and an add; its f64 results equal an
// unfused RK4 bit for bit, see tests/suite/gpu_agreement.rs; f32 matches the CPU bit for bit). Lane l
// of invocation g is trajectory slot g * LANES + l; buffers of per-trajectory values are
// lane-interleaved (`backend::gpu::layout`).

// Integrate the tangent beside the state (largest Lyapunov exponent).
override LYAP: bool = true;
// `madd` fused (f64 only, as `rk4::Real::madd`).
override FUSED: bool = false;
// Invocations per workgroup.
override WG: u32 = 64u;

// Marks a workgroup whose lanes use more than one phase table.
const MIXED: u32 = 0xffffffffu;

@group(0) @binding(0) var<uniform> disp: Dispatch;
@group(0) @binding(1) var<storage, read> traj: array<Trajectory>;
// What step m of a period reads, STEP_VEC4 vec4s per step and phase table (table-major): the
// channels at nodes 2m+1 and 2m+2, node 2S being node 0 (`layout::Layout::pack_nodes`). Node 2m
// comes from the previous step (carried), so one record per step serves the whole RK4 step: on
// a CPU adapter the loads, not the arithmetic, were the bottleneck.
@group(0) @binding(2) var<storage, read> nodes: array<vec4<T>>;
@group(0) @binding(3) var<storage, read_write> state: array<DevState>;
@group(0) @binding(4) var<storage, read_write> poincare: array<V>;
@group(0) @binding(5) var<storage, read_write> series: array<V>;
// Offset of each lane's node table in `nodes` (table * S * STEP_VEC4).
@group(0) @binding(6) var<storage, read> tables: array<VU>;
// Per workgroup: the table offset when every lane of the workgroup shares it, else MIXED.
// With one table the loads are uniform across the SIMD lanes (no gather).
@group(0) @binding(7) var<storage, read> workgroup_table: array<u32>;

// The mesh forces of a model's `contact(c, ph, y)` (`Model::contact_forces`): the drive-side
// force (>= 0) and the back-side force (<= 0), in units of K_m l.
struct Forces {
    drive: V,
    back: V,
}

// Add series sample `x` with forces `f` to the raw statistics (`backend::stat`); the
// operations of `backend::cpu::driver::accumulate`, as selects.
fn accumulate(s0: Stats, x: V, f: Forces, first: bool) -> Stats {
    var s = s0;
    if (first) {
        s.x_ref = x;
        s.x_min = x;
        s.x_max = x;
    }
    let d = x - s.x_ref;
    s.sum = s.sum + d;
    s.sum_sq = madd(d, d, s.sum_sq);
    s.x_min = select(s.x_min, x, x < s.x_min);
    s.x_max = select(s.x_max, x, x > s.x_max);
    s.force_max = select(s.force_max, f.drive, f.drive > s.force_max);
    let zero = V(0.0);
    s.loss = s.loss + select(zero, V(1.0), (f.drive == zero) & (f.back == zero));
    s.back = s.back + select(zero, V(1.0), f.back < zero);
    return s;
}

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

// Integrate invocation `g` from `disp.period_begin` to `disp.period_end`. `shared_table`
// selects the node loads: with `true` every lane reads `nodes[uni + ...]` (one address for the
// whole workgroup), with `false` each lane gathers from its own table `base`. The two calls
// below pass a constant, so the compiler builds two specialised loops.
fn integrate(g: u32, base: VU, uni: u32, shared_table: bool) {
    let p = traj[g];
    var st: DevState;
    if (disp.init != 0u) {
        let z = V(0.0);
        st = DevState(p.y0, s_unit(), z, z, Stats(z, z, z, z, z, z, z, z));
    } else {
        st = state[g];
    }
    var y = st.y;
    var d = st.d;
    var log_sum = st.log_sum;
    var status = st.status;
    var stats = st.st;
    if (all(status != V(0.0))) {
        return;
    }
    let c = p.c;
    let h = p.h;
    let hh = p.half_h;
    let h6 = p.sixth_h;
    let s_steps = disp.steps;

    // Loops of a software adapter may be cut short (llvmpipe stops every loop of a shader
    // after 65535 iterations in all); the host keeps dispatches far below that, and these
    // counters prove that every step and period of the dispatch ran (status 2 otherwise).
    var period = disp.period_begin;
    var all_diverged = false;
    var truncated = false;
    for (; period < disp.period_end; period = period + 1u) {
        var steps_done = 0u;
        let in_series = disp.series_ssp != 0u && period >= disp.series_first;
        let stride = select(s_steps, disp.series_stride, in_series);
        let series_base = g * disp.series_len + (period - disp.series_first) * disp.series_ssp;
        // Node 0 = node 2S, the second node of the period's last step.
        var last: StepPhase;
        if (shared_table) {
            last = load_shared(uni, s_steps - 1u);
        } else {
            last = load_lane(base, s_steps - 1u);
        }
        var ph0 = last.end;
        var sample = 0u;
        var rescales = V(0.0);
        for (var block = 0u; block < s_steps; block = block + stride) {
            if (in_series) {
                if (disp.series_len != 0u) {
                    series[series_base + sample] = s_head(y);
                }
                let first = period == disp.series_first && sample == 0u;
                stats = accumulate(stats, s_head(y), contact(c, ph0, y), first);
                sample = sample + 1u;
            }
            for (var m = block; m < block + stride; m = m + 1u) {
                var nd: StepPhase;
                if (shared_table) {
                    nd = load_shared(uni, m);
                } else {
                    nd = load_lane(base, m);
                }
                // Stage 1 at node 2m, stages 2 and 3 at the midpoint 2m+1, stage 4 at 2m+2.
                let s1 = rhs(c, ph0, y);
                let y2 = s_axpy(hh, s1.k, y);
                let s2 = rhs(c, nd.mid, y2);
                let y3 = s_axpy(hh, s2.k, y);
                let s3 = rhs(c, nd.mid, y3);
                let y4 = s_axpy(h, s3.k, y);
                let s4 = rhs(c, nd.end, y4);

                if (LYAP) {
                    let dk1 = tangent(c, ph0, s1.aux, d);
                    let d2 = s_axpy(hh, dk1, d);
                    let dk2 = tangent(c, nd.mid, s2.aux, d2);
                    let d3 = s_axpy(hh, dk2, d);
                    let dk3 = tangent(c, nd.mid, s3.aux, d3);
                    let d4 = s_axpy(h, dk3, d);
                    let dk4 = tangent(c, nd.end, s4.aux, d4);
                    d = s_combine(h6, dk1, dk2, dk3, dk4, d);
                    // rk4::tangent_rescale after every 8th step of the period: keeps a fast-
                    // decaying tangent out of the subnormal range; exact (a power of two).
                    if (m % 8u == 7u) {
                        let small = s_max_abs(d) < V(disp.tangent_tiny);
                        d = s_select(d, s_scale(d, V(disp.tangent_big)), small);
                        rescales = rescales + select(V(0.0), V(1.0), small);
                    }
                }

                y = s_combine(h6, s1.k, s2.k, s3.k, s4.k, y);
                ph0 = nd.end;
                steps_done = steps_done + 1u;
            }
        }
        if (steps_done != s_steps) {
            truncated = true;
            break;
        }

        // End of the period, tau = (period + 1) T: divergence first, then the tangent's
        // renormalisation (the order of `backend::cpu::driver`). A lane that diverged stays
        // marked; its values are garbage from here on and the host returns zeros for it.
        var bad = s_bad(y, V(disp.bound));
        if (LYAP) {
            let norm = s_norm(d);
            bad = bad | non_finite(norm) | !(norm > V(0.0));
            d = s_div(d, norm);
            if (period >= disp.transient) {
                // rk4::tangent_log_norm: ln(n) exactly when never rescaled (x - 0 = x).
                log_sum = log_sum + (ln_t(norm) - rescales * V(disp.tangent_ln_big));
            }
        }
        status = select(status, V(1.0), bad);
        if (all(status != V(0.0))) {
            all_diverged = true;
            break;
        }
        if (period >= disp.poincare_first) {
            s_store((g * disp.poincare_points + (period - disp.poincare_first)) * DIM, y);
        }
    }
    if (truncated || (period < disp.period_end && !all_diverged)) {
        status = V(2.0);
    }
    state[g] = DevState(y, d, log_sum, status, stats);
}

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(workgroup_id) wid: vec3<u32>) {
    let g = gid.x;
    if (g >= disp.groups) {
        return;
    }
    let uni = workgroup_table[wid.x];
    if (uni != MIXED) {
        integrate(g, tables[g], uni, true);
    } else {
        integrate(g, tables[g], 0u, false);
    }
}
