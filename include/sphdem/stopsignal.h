#ifndef SPHDEM_STOPSIGNAL_H
#define SPHDEM_STOPSIGNAL_H
/* Stop signals: what a batch system sends before it kills a job (SIGTERM at the limit, or the signal
   asked for with Slurm's --signal, often SIGUSR1), and Ctrl-C. The handler only records the first
   such signal on this rank; the time controller (ts.h) reads it once per step, the ranks agree on it
   in a reduction of that step, and the run then ends the step, writes its checkpoint and exits with
   SPH_EXIT_SIGNAL (app.h).
     SIGTERM, SIGINT, SIGUSR1, SIGUSR2   stop cleanly at the end of the step
     a second SIGINT                     ends the process at once (a person pressing Ctrl-C again)
   A repeated SIGTERM is not fatal: launchers and batch systems may deliver it twice (Open MPI's
   mpiexec forwards it, Slurm and PBS also send it to each task), and they send SIGKILL anyway when
   their grace time is over.
   PETSc's own handler (PetscInitialize, unless -no_signal_handler) stays in place for the signals of
   a crash (SIGSEGV, SIGFPE, SIGBUS, SIGILL, ...), which print PETSc's message and abort; PETSc 3.18
   does not catch the four stop signals, older versions caught SIGTERM: installing after
   PetscInitialize makes this handler win for them in either case. */
#include <petscsys.h>

/* Install the handler for the four stop signals (sigaction, restarting interrupted system calls).
   Call after PetscInitialize. Not collective. */
PETSC_EXTERN PetscErrorCode SphStopSignalInstall(void);
/* Whether SphStopSignalInstall ran in this process. */
PETSC_EXTERN PetscBool SphStopSignalInstalled(void);
/* The first stop signal this rank caught, 0 if none. Async-signal-safe read of the handler's flag. */
PETSC_EXTERN int SphStopSignalCaught(void);
/* "SIGTERM", "SIGINT", "SIGUSR1", "SIGUSR2", or "signal" for another number. */
PETSC_EXTERN const char *SphStopSignalName(int sig);
#endif
