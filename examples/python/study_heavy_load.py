# %% [markdown]
# # The study's heavy-load case, unworn and after 10^7 wear cycles
#
# A notebook-style script (cells marked `# %%`, runs as a plain script too): the study's pair
# (Table 1, built into `gearwear.Config()`), its mesh stiffness unworn and worn, and one
# trajectory of the gear dynamics at the heavy load F_m = 0.08 for each wear state. The study
# reports periodic motion at every wear state for this load; so does gearwear
# ("periodic-1", README: "Heavy load agrees"). The figure goes to `heavy_load.png` (or the
# directory given as the first argument), drawn headless with matplotlib's Agg backend.

# %%
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import gearwear  # noqa: E402

out_dir = pathlib.Path(sys.argv[1]) if len(sys.argv) > 1 else pathlib.Path(".")
config = gearwear.Config()  # the study's pair
geometry = gearwear.geometry(config)
print(f"contact ratio {geometry['contact_ratio']:.3f} (study: 2.23)")

# %% Mesh stiffness, unworn and after 1e7 cycles (N/m over one mesh period)
cycles = 1e7
unworn = gearwear.stiffness(config)
worn = gearwear.stiffness(config, wear_cycles=cycles)
print(f"mean mesh stiffness reduction at {cycles:.0e} cycles: {worn['reduction_percent']:.3f} % (study: 1.26 %)")

# %% One trajectory per wear state at the heavy load
cases = {
    "unworn": gearwear.simulate(config, load=0.08),
    f"{cycles:.0e} cycles": gearwear.simulate(config, load=0.08, wear_cycles=cycles),
}
for name, sim in cases.items():
    print(f"{name}: {sim['label']} (Lyapunov {sim['lyapunov_per_period']:+.4f} per period)")

# %% Plot: stiffness, time history, phase plane with the Poincaré points, spectrum
fig, ax = plt.subplots(2, 2, figsize=(11, 8))
ax[0, 0].plot(unworn["phase"], unworn["k_n_per_m"], label="unworn")
ax[0, 0].plot(worn["phase"], worn["k_n_per_m"], label=f"{cycles:.0e} cycles")
ax[0, 0].set(xlabel="mesh phase (mesh periods)", ylabel="mesh stiffness (N/m)")
for name, sim in cases.items():
    t, x = sim["series_mesh_periods"], sim["series_x"]
    last = t >= t[-1] - 10
    ax[0, 1].plot(t[last], x[last], label=name)
    p = sim["poincare"]
    ax[1, 0].plot(p[:, 0], p[:, 1], "o", ms=4, label=f"{name}: {sim['label']}")
    ax[1, 1].semilogy(sim["spectrum_frequency_ratio"], sim["spectrum_amplitude"] + 1e-12, label=name)
ax[0, 1].set(xlabel="time (mesh periods)", ylabel="x (-)")
ax[1, 0].set(xlabel="x (-)", ylabel="x' (-)", title="Poincaré points")
ax[1, 1].set(xlabel="frequency / w_h", ylabel="amplitude of x", xlim=(0, 4))
for a in ax.flat:
    a.legend(fontsize=8)
fig.suptitle("Study's pair, heavy load F_m = 0.08: periodic unworn and worn")
fig.tight_layout()
png = out_dir / "heavy_load.png"
fig.savefig(png, dpi=90)
print(f"wrote {png}")

# %% The study's finding, checked
assert all(sim["label"] == "periodic-1" for sim in cases.values()), cases
