/* Issue 14 probe: Intel MKL PARDISO behind IPOPT's runtime Pardiso loader.
 *
 * CasADi's IPOPT (3.14) can load a Pardiso library at run time (options
 * linear_solver = "pardiso", pardisolib = <this library>), but it expects the
 * pardiso-project.org (>= 4.0) interface: pardisoinit and pardiso take an
 * extra DPARM array and pardisoinit a SOLVER and an ERROR argument. MKL's
 * PARDISO has the older interface. This shim exports the pardiso-project
 * symbols and forwards to MKL (libmkl_rt, dlopen'ed from $PARDISO_MKL_RT or
 * "libmkl_rt.so.3"), translating the IPARM entries whose meaning differs.
 *
 * Build: gcc -O2 -shared -fPIC -o libpardiso_mkl_shim.so pardiso_mkl_shim.c -ldl
 */
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void (*mkl_pardisoinit_t)(void *pt, const int *mtype, int *iparm);
typedef void (*mkl_pardiso_t)(void *pt, const int *maxfct, const int *mnum, const int *mtype,
                              const int *phase, const int *n, const void *a, const int *ia,
                              const int *ja, int *perm, const int *nrhs, int *iparm,
                              const int *msglvl, void *b, void *x, int *error);

static mkl_pardisoinit_t mkl_init = NULL;
static mkl_pardiso_t mkl_solve = NULL;

static int load_mkl(void)
{
    if (mkl_solve) return 0;
    const char *path = getenv("PARDISO_MKL_RT");
    void *h = dlopen(path ? path : "libmkl_rt.so.3", RTLD_NOW | RTLD_LOCAL);
    if (!h) {
        fprintf(stderr, "pardiso_mkl_shim: cannot load MKL: %s\n", dlerror());
        return -1;
    }
    mkl_init = (mkl_pardisoinit_t)dlsym(h, "pardisoinit");
    mkl_solve = (mkl_pardiso_t)dlsym(h, "pardiso");
    if (!mkl_init || !mkl_solve) {
        fprintf(stderr, "pardiso_mkl_shim: MKL has no pardiso symbols\n");
        return -1;
    }
    return 0;
}

/* IPOPT writes pardiso-project settings into IPARM; keep the ones MKL reads the
 * same way (ordering, overwrite rhs, refinement, pivot eps, inertia outputs)
 * and map the others to MKL's values. */
static void to_mkl_iparm(int *iparm)
{
    iparm[2] = 0;                       /* threads: MKL_NUM_THREADS, not IPARM(3) */
    if (iparm[10] > 1) iparm[10] = 1;   /* scaling on */
    if (iparm[12] > 1) iparm[12] = 1;   /* weighted matching on */
    if (iparm[20] > 1) iparm[20] = 1;   /* Bunch-Kaufman pivoting */
    iparm[23] = getenv("PARDISO_MKL_TWO_LEVEL") ? 1 : 0;
    iparm[24] = 0;                      /* MKL's default solve */
    iparm[28] = 0;
    iparm[29] = 0;                      /* pardiso-project input, MKL output */
    iparm[34] = 0;                      /* one-based indices, as IPOPT passes */
    /* Probe overrides, e.g. PARDISO_MKL_IPARM="10=0,12=0,7=2" (zero-based positions). */
    const char *spec = getenv("PARDISO_MKL_IPARM");
    while (spec && *spec) {
        int pos, val, used = 0;
        if (sscanf(spec, "%d=%d%n", &pos, &val, &used) != 2 || pos < 0 || pos > 63) break;
        iparm[pos] = val;
        spec += used;
        if (*spec == ',') spec++;
    }
}

void pardisoinit(void *pt, const int *mtype, const int *solver, int *iparm, double *dparm, int *error)
{
    (void)solver; (void)dparm;
    if (load_mkl() != 0) { *error = -10; return; }
    memset(pt, 0, 64 * sizeof(void *));
    mkl_init(pt, mtype, iparm);
    *error = 0;
}

void pardiso(void *pt, const int *maxfct, const int *mnum, const int *mtype, const int *phase,
             const int *n, const double *a, const int *ia, const int *ja, int *perm,
             const int *nrhs, int *iparm, const int *msglvl, double *b, double *x, int *error,
             double *dparm)
{
    (void)dparm;
    if (load_mkl() != 0) { *error = -10; return; }
    to_mkl_iparm(iparm);
    mkl_solve(pt, maxfct, mnum, mtype, phase, n, a, ia, ja, perm, nrhs, iparm, msglvl, b, x, error);
}

/* IPOPT checks for this symbol to recognise the >= 4.0 interface. */
void pardiso_ipopt_newinterface(void) {}
/* Present, so IPOPT reads OMP_NUM_THREADS instead of warning. */
void pardiso_exist_parallel(void) {}
