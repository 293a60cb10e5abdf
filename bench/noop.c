/* dva_noop: a process that loads what `dva` loads and does nothing.
 *
 * Linked like the dva command (the same static archives and shared
 * libraries: NLopt, libcerf, libgomp, libm), it exits at once; its wall
 * time, timed by dva_e2e, is the floor under any `dva` run on the
 * machine: fork, exec, the loader mapping and binding those libraries,
 * their constructors, exit. The calls below never run (argc is never
 * that large) but keep each library a needed one under --as-needed. */
#include <complex.h>
#include <math.h>
#include <nlopt.h>
#include <omp.h>
#include <stdio.h>

#include <cerf.h>

int main(int argc, char **argv)
{
    (void)argv;
    if (argc > 1000000) {
        int major, minor, bugfix;
        nlopt_version(&major, &minor, &bugfix);
        double complex w = w_of_z(argc + 0.5 * I);
        printf("%d %d %g %g\n", major, omp_get_max_threads(), creal(w),
               sin((double)argc));
    }
    return 0;
}
