/* Stop signals (stopsignal.h): a handler that only records the signal. */
#include <sphdem/stopsignal.h>
#include <errno.h>
#include <signal.h>
#include <string.h>

static volatile sig_atomic_t caught         = 0;
static PetscBool             installed      = PETSC_FALSE;
static const int             stop_signals[] = {SIGTERM, SIGINT, SIGUSR1, SIGUSR2};

/* Only async-signal-safe work here: set the flag; on a second SIGINT restore the default action and
   raise it again (delivered when the handler returns), so that the process ends as killed by it. */
static void StopHandler(int sig)
{
  if (caught && sig == SIGINT) {
    (void)signal(SIGINT, SIG_DFL);
    (void)raise(SIGINT);
    return;
  }
  if (!caught) caught = sig;
}

PetscErrorCode SphStopSignalInstall(void)
{
  struct sigaction sa;

  PetscFunctionBeginUser;
  memset(&sa, 0, sizeof(sa));
  sa.sa_handler = StopHandler;
  sa.sa_flags   = SA_RESTART; /* a write of the checkpoint or of an output is not cut short */
  PetscCheck(sigemptyset(&sa.sa_mask) == 0, PETSC_COMM_SELF, PETSC_ERR_SYS, "sigemptyset failed");
  for (size_t k = 0; k < sizeof(stop_signals) / sizeof(stop_signals[0]); k++) PetscCheck(sigaddset(&sa.sa_mask, stop_signals[k]) == 0, PETSC_COMM_SELF, PETSC_ERR_SYS, "sigaddset failed");
  for (size_t k = 0; k < sizeof(stop_signals) / sizeof(stop_signals[0]); k++)
    PetscCheck(sigaction(stop_signals[k], &sa, NULL) == 0, PETSC_COMM_SELF, PETSC_ERR_SYS, "Cannot install the handler of %s: %s", SphStopSignalName(stop_signals[k]), strerror(errno));
  installed = PETSC_TRUE;
  PetscFunctionReturn(0);
}

PetscBool SphStopSignalInstalled(void)
{
  return installed;
}

int SphStopSignalCaught(void)
{
  return (int)caught;
}

const char *SphStopSignalName(int sig)
{
  switch (sig) {
  case SIGTERM: return "SIGTERM";
  case SIGINT: return "SIGINT";
  case SIGUSR1: return "SIGUSR1";
  case SIGUSR2: return "SIGUSR2";
  default: return "signal";
  }
}
