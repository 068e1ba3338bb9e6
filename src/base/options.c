#define _POSIX_C_SOURCE 200809L /* nanosleep under -std=c11 */
#include <sphdem/options.h>
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

PetscErrorCode SphOptionsCheckBool(MPI_Comm comm, const char name[])
{
  static const char *const ok[]      = {"", "1", "0", "true", "false", "yes", "no", "on", "off"};
  char                     value[64] = "";
  PetscBool                set, valid = PETSC_FALSE;

  PetscFunctionBeginUser;
  PetscCall(PetscOptionsGetString(NULL, NULL, name, value, sizeof(value), &set));
  if (!set) PetscFunctionReturn(0);
  for (size_t k = 0; k < sizeof(ok) / sizeof(ok[0]) && !valid; k++) PetscCall(PetscStrcasecmp(value, ok[k], &valid));
  PetscCheck(valid, comm, PETSC_ERR_ARG_WRONG, "%s expects true or false (also yes/no, on/off, 1/0), got '%s'", name, value);
  PetscFunctionReturn(0);
}

/* The option's full name (-prefix_name) and its value string, if given. */
static PetscErrorCode GetValue(PetscOptionItems *po, const char opt[], char full[], size_t nfull, char value[], size_t nvalue, PetscBool *set)
{
  PetscFunctionBeginUser;
  PetscCall(PetscSNPrintf(full, nfull, "-%s%s", po->prefix ? po->prefix : "", opt + 1));
  value[0] = 0;
  PetscCall(PetscOptionsGetString(po->options, po->prefix, opt, value, nvalue, set));
  PetscFunctionReturn(0);
}

/* strtod over the whole token: a finite number and nothing after it. */
static PetscBool IsFiniteNumber(const char *s)
{
  char  *end;
  double v;
  if (!s[0]) return PETSC_FALSE;
  errno = 0;
  v     = strtod(s, &end);
  return (PetscBool)(end != s && *end == 0 && isfinite(v));
}

PetscErrorCode SphOptionsReal_Private(PetscOptionItems *PetscOptionsObject, const char opt[], const char text[], const char man[], PetscReal cur, PetscReal *value, PetscBool *set)
{
  char      full[256], s[256];
  PetscBool given;

  PetscFunctionBeginUser;
  PetscCall(GetValue(PetscOptionsObject, opt, full, sizeof(full), s, sizeof(s), &given));
  PetscCheck(!given || IsFiniteNumber(s), PetscOptionsObject->comm, PETSC_ERR_ARG_WRONG, "%s expects a finite number, got '%s'", full, s);
  PetscCall(PetscOptionsReal_Private(PetscOptionsObject, opt, text, man, cur, value, set));
  PetscFunctionReturn(0);
}

PetscErrorCode SphOptionsInt_Private(PetscOptionItems *PetscOptionsObject, const char opt[], const char text[], const char man[], PetscInt cur, PetscInt *value, PetscBool *set)
{
  char      full[256], s[256], *end = NULL;
  PetscBool given;
  long long v = 0;

  PetscFunctionBeginUser;
  PetscCall(GetValue(PetscOptionsObject, opt, full, sizeof(full), s, sizeof(s), &given));
  if (given) {
    errno = 0;
    v     = strtoll(s, &end, 10);
    PetscCheck(s[0] && end != s && *end == 0, PetscOptionsObject->comm, PETSC_ERR_ARG_WRONG, "%s expects a whole number, got '%s'", full, s);
    PetscCheck(errno != ERANGE && v >= PETSC_MIN_INT && v <= PETSC_MAX_INT, PetscOptionsObject->comm, PETSC_ERR_ARG_OUTOFRANGE, "%s %s is out of range: it must lie in [%" PetscInt_FMT ", %" PetscInt_FMT "]", full, s, (PetscInt)PETSC_MIN_INT,
               (PetscInt)PETSC_MAX_INT);
  }
  PetscCall(PetscOptionsInt_Private(PetscOptionsObject, opt, text, man, cur, value, set, PETSC_MIN_INT, PETSC_MAX_INT));
  PetscFunctionReturn(0);
}

PetscErrorCode SphOptionsRealArray_Private(PetscOptionItems *PetscOptionsObject, const char opt[], const char text[], const char man[], PetscReal value[], PetscInt *n, PetscBool *set)
{
  char      full[256], s[4096];
  PetscBool given;

  PetscFunctionBeginUser;
  PetscCall(GetValue(PetscOptionsObject, opt, full, sizeof(full), s, sizeof(s), &given));
  if (given) {
    PetscInt count = 0;
    char    *tok   = s;
    PetscCheck(strlen(s) < sizeof(s) - 1, PetscOptionsObject->comm, PETSC_ERR_ARG_SIZ, "%s: value too long (at most %d characters)", full, (int)sizeof(s) - 2);
    PetscCheck(s[0], PetscOptionsObject->comm, PETSC_ERR_ARG_WRONG, "%s expects numbers separated by commas, got no value", full);
    while (tok) {
      char *comma = strchr(tok, ',');
      if (comma) *comma = 0;
      count++;
      PetscCheck(IsFiniteNumber(tok), PetscOptionsObject->comm, PETSC_ERR_ARG_WRONG, "%s expects finite numbers separated by commas, got '%s' as number %" PetscInt_FMT, full, tok, count);
      tok = comma ? comma + 1 : NULL;
    }
    PetscCheck(count <= *n, PetscOptionsObject->comm, PETSC_ERR_ARG_SIZ, "%s expects at most %" PetscInt_FMT " numbers, got %" PetscInt_FMT, full, *n, count);
  }
  PetscCall(PetscOptionsRealArray_Private(PetscOptionsObject, opt, text, man, value, n, set));
  PetscFunctionReturn(0);
}

PetscErrorCode SphCheckCollective(MPI_Comm comm, PetscBool bad, PetscErrorCode code, const char msg[])
{
  PetscMPIInt rank, size, first, mine;
  char        buf[SPH_CHECK_MSG_LEN] = "";

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCallMPI(MPI_Comm_size(comm, &size));
  mine = bad ? rank : size;
  PetscCallMPI(MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, comm));
  if (first == size) PetscFunctionReturn(0);
  if (rank == first) PetscCall(PetscStrncpy(buf, msg && msg[0] ? msg : "(no message)", sizeof(buf)));
  PetscCallMPI(MPI_Bcast(buf, (PetscMPIInt)sizeof(buf), MPI_CHAR, first, comm));
  if (size > 1) SETERRQ(comm, code, "%s (found on rank %d)", buf, first);
  SETERRQ(comm, code, "%s", buf);
}

int SphErrorOnAllRanks(MPI_Comm errcomm, double wait_s)
{
  MPI_Request           req;
  int                   done = 0;
  const double          t0   = MPI_Wtime();
  const struct timespec ms   = {0, 1000000};

  if (MPI_Ibarrier(errcomm, &req) != MPI_SUCCESS) return 0;
  while (!done && MPI_Wtime() - t0 < wait_s) {
    if (MPI_Test(&req, &done, MPI_STATUS_IGNORE) != MPI_SUCCESS) return 0;
    if (!done) (void)nanosleep(&ms, NULL);
  }
  return done;
}
