"""Probe helper (eighth session, 2026-12-17): which option names CasADi's bundled FATROP accepts.

Solves a 3-stage toy OCP once per candidate option; prints ok / REJECT ("Fatrop option not
supported"). Output: ``benchmarks/runs/2026-12-17/session8/fatrop_warm_options.txt`` (CasADi 3.8.2,
Fatrop 1.1.8). Usage: ``python benchmarks/probes/fatrop/fatrop_warm_options_check.py``.
"""
import casadi as ca, sys, json
def tryopt(name, val):
    opti = ca.Opti()
    X=[];U=[]
    for k in range(4):
        X.append(opti.variable(2))
        if k<3: U.append(opti.variable(1))
    for k in range(4):
        if k<3: opti.subject_to(X[k+1]==ca.vertcat(X[k][0]+0.1*X[k][1], X[k][1]+0.1*U[k]))
        if k==0: opti.subject_to(X[0]==ca.vertcat(1,0))
        if k<3: opti.subject_to(opti.bounded(-1,U[k],1))
    opti.minimize(sum(ca.sumsqr(x) for x in X)+sum(ca.sumsqr(u) for u in U))
    opti.solver("fatrop", {"structure_detection":"auto","expand":True,"print_time":False,"fatrop":{name:val, "print_level":0}})
    try:
        opti.solve(); return "ok"
    except RuntimeError as e:
        s=str(e)
        return "REJECT" if "not supported" in s else "other: "+s.splitlines()[-1][:120]
cands = [("mu_init",1e-4),("bound_push",1e-6),("bound_frac",1e-6),("warm_start_init_point",True),("warm_start_mult_bound_push",1e-6),
 ("warm_start_bound_push",1e-6),("warm_start_bound_frac",1e-6),("kappa_d",1e-5),("tol",1e-6),("max_iter",100),("linsol_iterative_refinement",True),
 ("iterative_refinement",True),("linsol_it_ref",True),("linsol_increased_accuracy",True),("mu_min",1e-9),("mu_strategy","adaptive"),
 ("acceptable_tol",1e-5),("tol_acceptable",1e-5),("acceptable_iter",15),("delta_w0",1e-4),("delta_wmin",1e-20),("kappa_wmin",1/3),("kappa_wplus",8.),
 ("kappa_sigma",1e10),("kappa_eta",10.),("kappa_mu",0.2),("theta_mu",1.5),("smax",100.),("lam_max",1000.),("lammax",1000.),("bound_mult_init_val",1.0),
 ("accept_every_trial_step",False),("ls_scaling",True),("recalc_y",False),("recalc_y_feas_tol",1e-5),("mu_linear_decrease_factor",0.2),
 ("mu_superlinear_decrease_power",1.5),("barrier_tol_factor",10.),("mu_allow_fast_monotone_decrease",True),("constr_viol_tol",1e-4),("compl_inf_tol",1e-4),
 ("dual_inf_tol",1.),("tau_min",0.99),("max_soc",4),("kappa_c",0.),("delta_c_stripe",1e-2),("linsol_lu_fact_tol",1e-5),("linsol_perturbed_mode",False),
 ("linsol_diagnostic",False),("warm_start",True),("mu_oracle","quality-function"),("print_level",5),("tolerance",1e-6),("max_watchdog_steps",4),("watchdog_shortened_iter_trigger",10),
 ("constr_mult_init_max",1000.),("bound_relax_factor",1e-8),("nlp_scaling_method","none"),("obj_scaling_factor",1.0),("iterative_refinement_SOC",True),("it_ref_acc",1e-8)]
for n,v in cands:
    print(f"{n:35s} {v!r:12} {tryopt(n,v)}", flush=True)
