"""A 3-variable NLP solved with MUMPS or the MKL PARDISO shim: python smoke.py {mumps,pardiso} [msglvl]."""
import os, sys, casadi as ca
x = ca.MX.sym("x", 3)
f = (x[0]-1)**2 + 10*(x[1]-x[0]**2)**2 + x[2]**2
g = ca.vertcat(x[0]+x[1]+x[2], x[0]*x[2])
opts = {"ipopt.linear_solver": sys.argv[1], "ipopt.print_level": 5}
if sys.argv[1] == "pardiso":
    opts["ipopt.pardisolib"] = os.environ.get("PARDISO_SHIM", "libpardiso_mkl_shim.so")
    opts["ipopt.pardiso_msglvl"] = int(sys.argv[2]) if len(sys.argv) > 2 else 0
S = ca.nlpsol("s", "ipopt", {"x": x, "f": f, "g": g}, opts)
r = S(x0=[0.5, 0.5, 0.5], lbg=[1, -1], ubg=[1, 0.1], lbx=-5, ubx=5)
print("x", r["x"], S.stats()["return_status"])
