#include <sphdem/log.h>

PetscClassId  SPH_CLASSID;
PetscLogEvent SPH_ContactLaw;
PetscLogEvent SPH_Setup, SPH_Partition, SPH_Migrate, SPH_Sort, SPH_HaloBuild, SPH_HaloUpdate, SPH_CellList, SPH_FluidPairs, SPH_Integrate, SPH_TimeStep, SPH_Diagnostics, SPH_Output, SPH_BoundaryPressure, SPH_BodyRepulsion, SPH_WallRepulsion,
    SPH_Shifting, SPH_BodyFluidForce, SPH_ContactSearch, SPH_BodyReduce, SPH_BodyMotion, SPH_Probes;

PetscErrorCode SphLogRegister(void)
{
  static PetscBool done = PETSC_FALSE;

  PetscFunctionBeginUser;
  if (done) PetscFunctionReturn(0);
  done = PETSC_TRUE;
  PetscCall(PetscClassIdRegister("sphdem", &SPH_CLASSID));
  PetscCall(PetscLogEventRegister("SphSetup", SPH_CLASSID, &SPH_Setup));
  PetscCall(PetscLogEventRegister("SphPartition", SPH_CLASSID, &SPH_Partition));
  PetscCall(PetscLogEventRegister("SphMigrate", SPH_CLASSID, &SPH_Migrate));
  PetscCall(PetscLogEventRegister("SphSort", SPH_CLASSID, &SPH_Sort));
  PetscCall(PetscLogEventRegister("SphHaloBuild", SPH_CLASSID, &SPH_HaloBuild));
  PetscCall(PetscLogEventRegister("SphHaloUpdate", SPH_CLASSID, &SPH_HaloUpdate));
  PetscCall(PetscLogEventRegister("SphCellList", SPH_CLASSID, &SPH_CellList));
  PetscCall(PetscLogEventRegister("SphFluidPairs", SPH_CLASSID, &SPH_FluidPairs));
  PetscCall(PetscLogEventRegister("SphBoundaryPres", SPH_CLASSID, &SPH_BoundaryPressure));
  PetscCall(PetscLogEventRegister("SphBodyRepulsion", SPH_CLASSID, &SPH_BodyRepulsion));
  PetscCall(PetscLogEventRegister("SphWallRepulsion", SPH_CLASSID, &SPH_WallRepulsion));
  PetscCall(PetscLogEventRegister("SphShifting", SPH_CLASSID, &SPH_Shifting));
  PetscCall(PetscLogEventRegister("SphIntegrate", SPH_CLASSID, &SPH_Integrate));
  PetscCall(PetscLogEventRegister("SphTimeStep", SPH_CLASSID, &SPH_TimeStep));
  PetscCall(PetscLogEventRegister("SphDiagnostics", SPH_CLASSID, &SPH_Diagnostics));
  PetscCall(PetscLogEventRegister("SphOutput", SPH_CLASSID, &SPH_Output));
  PetscCall(PetscLogEventRegister("SphContactLaw", SPH_CLASSID, &SPH_ContactLaw));
  PetscCall(PetscLogEventRegister("SphBodyFluidForce", SPH_CLASSID, &SPH_BodyFluidForce));
  PetscCall(PetscLogEventRegister("SphContactSearch", SPH_CLASSID, &SPH_ContactSearch));
  PetscCall(PetscLogEventRegister("SphBodyReduce", SPH_CLASSID, &SPH_BodyReduce));
  PetscCall(PetscLogEventRegister("SphBodyMotion", SPH_CLASSID, &SPH_BodyMotion));
  PetscCall(PetscLogEventRegister("SphProbes", SPH_CLASSID, &SPH_Probes));
  PetscFunctionReturn(0);
}
