"""Fig. 7 of the paper from Python: fig7's run with matplotlib.

(b) the contact force along z, estimated (solid) and true (dotted);
(c) the displacement along y (solid) and z (dotted);
(d) the stiffness: the model Eq. (6) (dotted), realised from the estimated
    force (dashed) and from the true force (solid).

    python python/examples/fig7.py --out fig7_python.png
"""

import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import compliance_display as cd  # noqa: E402


def figure(result, path):
    """Draws the three panels of Fig. 7 from `experiment`'s result into `path`."""
    c = result["columns"]
    t = c["t_s"]
    fig, (b, d_ax, k) = plt.subplots(3, 1, figsize=(9, 10), sharex=True)
    b.plot(t, c["fz_est_n"], "-", lw=1, label="estimated")
    b.plot(t, c["fz_true_n"], ":", lw=1.5, label="true (force sensor)")
    b.set_ylabel("f_z [N]")
    b.set_title("(b) contact force along z")
    b.legend(loc="best")
    d_ax.plot(t, c["y_mm"], "-", lw=1, label="y")
    d_ax.plot(t, c["z_mm"], ":", lw=1.5, label="z")
    d_ax.set_ylabel("displacement [mm]")
    d_ax.set_title("(c) displacement in hand coordinates")
    d_ax.legend(loc="best")
    k.plot(t, c["k_model_n_per_mm"], ":", lw=1.5, label="model, Eq. (6)")
    k.plot(t, c["k_realized_est_n_per_mm"], "--", lw=1, label="realised (estimated force)")
    k.plot(t, c["k_realized_true_n_per_mm"], "-", lw=1, label="realised (true force)")
    k.set_ylabel("K_z [N/mm]")
    k.set_xlabel("time [s]")
    k.set_title("(d) displayed stiffness")
    k.legend(loc="best")
    m = result["metrics"]
    fig.suptitle(
        f"{result['name']}: stiffness RMS error {100 * m['stiffness_rms_rel_error']:.2f} % "
        f"(true force), {100 * m['stiffness_est_rms_rel_error']:.2f} % (estimated)"
    )
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--scenario", default="fig7", help="built-in name or TOML path")
    p.add_argument("--out", default="fig7_python.png", help="PNG to write")
    a = p.parse_args(argv)
    result = cd.experiment(cd.Scenario.load(a.scenario))
    figure(result, a.out)
    m = result["metrics"]
    print(f"wrote {a.out}: {m['samples']} samples after settling, "
          f"stiffness RMS error {100 * m['stiffness_rms_rel_error']:.2f} %")
    return result


if __name__ == "__main__":
    main()
