# The reference values of tests/it/fatigue.rs (dirlik_and_tovo_benasciutti_match_flife_...):
# FLife 2.3 (PyPI: pip install FLife) on band-limited PSDs. Run: python3 bench/flife_spectral_reference.py
import numpy as np, FLife
f = np.linspace(0, 20, 200001)
def band(f1, f2, var):
    a = var / (f2 - f1)
    return np.where((f >= f1) & (f <= f2), a, 0.0)
cases = {
  "narrow unimodal 0.8-1.4 Hz": band(0.8, 1.4, 25.0),
  "bimodal 0.1-0.15 + 5-6 Hz (low dominant, far apart)": band(0.1, 0.15, 20.0) + band(5.0, 6.0, 5.0),
  "wide unimodal 0.2-4 Hz": band(0.2, 4.0, 25.0),
  "bimodal 0.1-0.12 + 4-4.5 Hz (alpha2 0.3)": band(0.1, 0.12, 23.0) + band(4.0, 4.5, 2.0),
  "bimodal 0.3-0.4 + 3-3.5 Hz (low dominant)": band(0.3, 0.4, 20.0) + band(3.0, 3.5, 5.0),
  "bimodal 0.3-0.4 + 6-7 Hz (equal)": band(0.3, 0.4, 12.0) + band(6.0, 7.0, 12.0),
  "bimodal 0.3-0.5 + 1.5-2 Hz (high dominant)": band(0.3, 0.5, 5.0) + band(1.5, 2.0, 20.0),
}
C = 1e12
for name, psd in cases.items():
    sd = FLife.SpectralData(input={'PSD': psd, 'f': f})
    m = sd.moments
    a1, a2 = sd.alpha1, sd.alpha2
    dk = FLife.Dirlik(sd); tb = FLife.TovoBenasciutti(sd)
    out = [name, [float(x) for x in m[:5]], float(a1), float(a2)]
    for k in (3.0, 5.0):
        out.append((k, 1/dk.get_life(C, k), 1/tb.get_life(C, k, method='method 2'), float(tb._calculate_coefficient('method 2'))))
    print(repr(out).replace('np.float64(','').replace(')',''))
