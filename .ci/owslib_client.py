"""OWSLib (PyPI) drives the service as an OGC API - Processes client, with an API key in a
header: the catalogue, a synchronous execution, an asynchronous one followed to its results,
and a refusal without the key. Usage: python3 .ci/owslib_client.py URL KEY"""
import json
import sys
import time
import urllib.error
import urllib.request

from owslib.ogcapi.processes import Processes

url, key = sys.argv[1].rstrip("/") + "/", sys.argv[2]
headers = {"Authorization": f"Bearer {key}"}
p = Processes(url, headers=dict(headers))
ids = [x["id"] for x in p.processes()]
assert {"modal", "analytic", "pde", "lifetime"} <= set(ids), ids
desc = p.process("analytic")
assert desc["id"] == "analytic", desc
inputs = {"structure": {"sdof": {"mass_kg": 1, "stiffness_n_per_m": 10, "damping_ratio": 0.05}},
          "load": {"white_noise": {"mean_n": 30, "std_n": 5}}}
doc = p.execute("analytic", inputs)
std = doc["displacement"]["std_m"]
# White force of σ_F 5 N held over Δt 0.05 s on m 1 kg, k 10 N/m, ζ 0.05: σ² = σ_F² Δt / (2 k c).
exact = (25 * 0.05 / (2 * 10 * 2 * 0.05 * 10 ** 0.5)) ** 0.5
assert abs(std / exact - 1) < 1e-4, (std, exact)
status = Processes(url, headers=dict(headers)).execute("modal", {"structure": {"tower": "nrel5mw-thesis"}}, async_=True)
job = status["jobID"]
for _ in range(600):
    req = urllib.request.Request(f"{url}jobs/{job}", headers=headers)
    s = json.load(urllib.request.urlopen(req))
    if s["status"] in ("successful", "failed", "dismissed"):
        break
    time.sleep(0.1)
assert s["status"] == "successful", s
req = urllib.request.Request(f"{url}jobs/{job}/results", headers=headers)
modes = json.load(urllib.request.urlopen(req))
f1 = modes["modes"][0]["frequency_hz"]
assert 0.3 < f1 < 0.35, f1
try:
    urllib.request.urlopen(f"{url}jobs/{job}")
    raise AssertionError("served without a key")
except urllib.error.HTTPError as e:
    assert e.code == 401 and e.headers["WWW-Authenticate"].startswith("Bearer"), e
print(f"OWSLib: {len(ids)} processes, analytic σ {std:.4f} m, modal job {job} f1 {f1:.4f} Hz, 401 without the key")
