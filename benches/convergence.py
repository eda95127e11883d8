"""Convergence of wingstroke means with the number of samples N (docs/model.md section 8).

For each of the ten Table S6 kinematics (Aiello et al. 2021; n and beta_r from Table S4) on the
example moth's wing (200 strips), the change of the mean force vector relative to its N = 4096
value, |F_N - F_4096| / |F_4096|, and of the mean pitching moment relative to m g r2. The
default N (mothbem.DEFAULT_N_SAMPLES) is the smallest N here from which every species stays
within 0.1 %.

Run: python benches/convergence.py
"""

from __future__ import annotations

import numpy as np

import mothbem as mb

NS = (64, 128, 192, 256, 384, 512, 768, 1024)


def main() -> None:
    moth = mb.example_moth()
    worst = {n: (0.0, "", 0.0) for n in NS}
    for code in mb.species():
        kin = mb.table_s6_kinematics(code)
        ref = mb.evaluate(moth, kin, n_samples=4096)
        for n in NS:
            r = mb.evaluate(moth, kin, n_samples=n)
            df = np.linalg.norm(r.force_mean - ref.force_mean) / np.linalg.norm(ref.force_mean)
            dm = abs(r.moment_mean[1] - ref.moment_mean[1]) / (ref.weight * ref.r2)
            if df > worst[n][0]:
                worst[n] = (df, code, worst[n][2])
            worst[n] = (worst[n][0], worst[n][1], max(worst[n][2], dm))
    print(
        "| N | worst species | worst relative change of mean force | "
        "worst change of mean M_y / (m g r2) |"
    )
    print("|---|---|---|---|")
    for n in NS:
        df, code, dm = worst[n]
        mark = " (default)" if n == mb.DEFAULT_N_SAMPLES else ""
        print(f"| {n}{mark} | {code} | {df:.1e} | {dm:.1e} |")


if __name__ == "__main__":
    main()
