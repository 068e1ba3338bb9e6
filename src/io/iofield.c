#include <sphdem/iofield.h>
#include <sphdem/registry.h>
#include <string.h>

static SphRegistry          Fields = {.what = "output field", .size = sizeof(SphIOFieldOps)};
static const SphIOFieldOps *List[SPH_REGISTRY_MAX];
static PetscBool            Registered;

PetscErrorCode SphIOFieldRegisterAll(void)
{
  PetscFunctionBeginUser;
  if (Registered) PetscFunctionReturn(0);
  Registered = PETSC_TRUE; /* first, since SphIOFieldRegister calls back here */
  SPH_REGISTER_BUILTIN(SphIOFieldOps, SphIOFieldRegister, velocity);
  SPH_REGISTER_BUILTIN(SphIOFieldOps, SphIOFieldRegister, density);
  SPH_REGISTER_BUILTIN(SphIOFieldOps, SphIOFieldRegister, pressure);
  SPH_REGISTER_BUILTIN(SphIOFieldOps, SphIOFieldRegister, mass);
  SPH_REGISTER_BUILTIN(SphIOFieldOps, SphIOFieldRegister, kind);
  SPH_REGISTER_BUILTIN(SphIOFieldOps, SphIOFieldRegister, rank);
  SPH_REGISTER_BUILTIN(SphIOFieldOps, SphIOFieldRegister, id);
  SPH_REGISTER_BUILTIN(SphIOFieldOps, SphIOFieldRegister, body);
  SPH_REGISTER_BUILTIN(SphIOFieldOps, SphIOFieldRegister, normal);
  SPH_REGISTER_BUILTIN(SphIOFieldOps, SphIOFieldRegister, surface_distance);
  PetscFunctionReturn(0);
}

PetscErrorCode SphIOFieldRegister(const char name[], const SphIOFieldOps *ops)
{
  PetscFunctionBeginUser;
  PetscCall(SphIOFieldRegisterAll());
  PetscCheck(ops && ops->Get && (ops->ncol == 1 || ops->ncol == 3) && ops->type >= SPH_IO_REAL && ops->type <= SPH_IO_I64, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG,
             "Output field \"%s\": Get is required, with 1 or 3 values per particle of type real, int32 or int64", name ? name : "(null)");
  PetscCheck(ops->units && ops->units[0], PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "Output field \"%s\": units are required (SI, \"1\" if dimensionless): every dataset carries them", name ? name : "(null)");
  /* the particle files' own datasets and group (io.c): the geometry, the XDMF topology's
     connectivity, the walls' changing fields */
  PetscCheck(!name || (strcmp(name, "position") && strcmp(name, "connectivity") && strcmp(name, "walls")), PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "Output field \"%s\": the name is taken by the particle files' own dataset", name);
  PetscCall(SphRegistryAdd(&Fields, name, ops, NULL));
  for (PetscInt k = 0; k < Fields.n; k++) List[k] = (const SphIOFieldOps *)Fields.entry[k];
  PetscFunctionReturn(0);
}

PetscErrorCode SphIOFieldList(PetscInt *n, const SphIOFieldOps *const **fields)
{
  PetscFunctionBeginUser;
  PetscCall(SphIOFieldRegisterAll());
  *n      = Fields.n;
  *fields = List;
  PetscFunctionReturn(0);
}
