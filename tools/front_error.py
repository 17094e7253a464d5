"""Compare a dam-break run's front with Martin & Moyce (1952) (analysis helper)."""
import sys, json
import numpy as np
MM = np.array([(0.41,1.11),(0.84,1.22),(1.19,1.44),(1.43,1.67),(1.63,1.89),(1.83,2.11),(1.98,2.33),(2.20,2.56),(2.32,2.78),(2.51,3.00),(2.65,3.22),(2.83,3.44),(2.98,3.67),(3.11,3.89),(3.33,4.11)])
run = sys.argv[1]
a = float(sys.argv[2]) if len(sys.argv) > 2 else 0.146
d = np.genfromtxt(run + "/probes/front.csv", delimiter=",", names=True)
T = d["time_s"] * np.sqrt(2 * 9.81 / a)
Z = d["front_m"] / a
err = []
for t, z in MM:
    zs = np.interp(t, T, Z)
    err.append((zs - z) / z)
    print(f"T={t:.2f} Z_mm={z:.2f} Z={zs:.3f} err={100*(zs-z)/z:+.1f}%")
err = np.array(err)
late = MM[:, 0] >= 1.4
print(f"mean |err| {100*np.abs(err).mean():.2f}%  max late {100*np.abs(err[late]).max():.2f}%  max early {100*np.abs(err[~late]).max():.2f}%")
