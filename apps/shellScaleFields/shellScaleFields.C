/*---------------------------------------------------------------------------*\
  snapfoam: reduced shell model of a pre-stressed aileron coupled to OpenFOAM
-------------------------------------------------------------------------------
License
    This file is part of snapfoam, GPL-3.0-or-later (see the repository).

Application
    shellScaleFields

Group
    grpPreProcessingUtilities

Description
    Rescales the start fields of an incompressible case (time 0) from the
    freestream velocity they were solved at (-from) to the velocity the case
    is set up for (-to), at the same shape: every field is multiplied by
    r^(-t), r = to/from, where t is the exponent of time in its dimensions
    (U and phi by r, kinematic p and k by r^2, epsilon by r^3, omega and nut
    by r; a length such as cellDisplacement is left as it is).

    Why: a velocity loop starts each velocity from the previous velocity's
    solution (mapped, or on the moved mesh). At a fixed shape the steady
    flow past the shell scales with the freestream (the forces as U^2 to
    about 0.2% over 10-30 m/s on the aileron, 0.37% on the snap test case:
    ctest continuation.scalingSnap), so the
    scaled fields are that velocity's solution up to the Reynolds number's
    small effect and the change of shape, where the unscaled ones are off by
    the whole velocity step (50% from 10 to 15 m/s).

    Only the internal values are scaled: boundary conditions that fix a
    value (the inlet's Uinf, the outlet's p) are the case's, for the new
    velocity already, and the others are evaluated from the internal field
    when the solver reads them. A field with a mass or temperature
    dimension (not kinematic) is refused: its scaling is not U's alone.
    Point fields (the motion solver's pointDisplacement) are not flow
    fields and are left as they are.

Usage
    shellScaleFields [-case DIR] -from U0 -to U1

\*---------------------------------------------------------------------------*/

#include "argList.H"
#include "fvMesh.H"
#include "volFields.H"
#include "surfaceFields.H"
#include "IOobjectList.H"
#include "dlLibraryTable.H"

#include "dictionaryReading.H"

#include <cmath>

using namespace Foam;

namespace
{

// r^(-t) for the dimensions of a kinematic field; a FatalError for others
scalar velocityScale(const word& name, const dimensionSet& dims, const scalar r)
{
    if (dims[dimensionSet::MASS] != 0 || dims[dimensionSet::TEMPERATURE] != 0
     || dims[dimensionSet::MOLES] != 0 || dims[dimensionSet::CURRENT] != 0
     || dims[dimensionSet::LUMINOUS_INTENSITY] != 0)
    {
        FatalErrorInFunction
            << "field " << name << " has dimensions " << dims << ": only kinematic fields"
            << " (length and time) scale with the velocity alone" << exit(FatalError);
    }
    return std::pow(r, -dims[dimensionSet::TIME]);
}

// Scales the internal values of every field of this type in the time
// folder; the number of fields scaled
template<class FieldType>
label scaleFields(const fvMesh& mesh, const IOobjectList& objects, const scalar r)
{
    label n = 0;
    for (const word& name : objects.sortedNames(FieldType::typeName))
    {
        FieldType field
        (
            IOobject(name, mesh.time().timeName(), mesh, IOobject::MUST_READ, IOobject::NO_WRITE, false),
            mesh
        );
        const scalar s = velocityScale(field.name(), field.dimensions(), r);
        if (s != 1)
        {
            field.primitiveFieldRef() *= s;
            field.write();
        }
        Info<< "    " << field.name() << " " << field.dimensions() << ": x " << s << endl;
        ++n;
    }
    return n;
}

} // End anonymous namespace


int main(int argc, char *argv[])
{
    argList::addNote
    (
        "Rescales the start fields (time 0) from the freestream velocity they"
        " were solved at to the case's, at the same shape"
    );
    argList::noParallel();
    argList::addOption("from", "U0", "the freestream velocity the fields were solved at (m/s, > 0)");
    argList::addOption("to", "U1", "the freestream velocity of the case (m/s, > 0)");

    #include "setRootCase.H"
    #include "createTime.H"

    if (!args.found("from") || !args.found("to"))
    {
        FatalErrorInFunction << "both -from and -to are required (the velocities in m/s)" << exit(FatalError);
    }
    const scalar from = shellCoupling::readOptionScalar(args, "from", 1e4);
    const scalar to = shellCoupling::readOptionScalar(args, "to", 1e4);
    if (!(from > 0) || !(to > 0))
    {
        FatalErrorInFunction << "-from " << from << " and -to " << to << " must both be > 0"
            << exit(FatalError);
    }
    const scalar r = to/from;

    // Patch types of other libraries (wall functions, ...) are read and
    // written back as they are, as generic patch fields (as mapFields and
    // foamFormatConvert do): only the internal values change
    if (!runTime.libs().open(fileName("libgenericPatchFields.so")))
    {
        FatalErrorInFunction << "cannot load libgenericPatchFields.so" << exit(FatalError);
    }

    runTime.setTime(instant(0, "0"), 0);
    fvMesh mesh
    (
        IOobject(fvMesh::defaultRegion, runTime.timeName(), runTime, IOobject::MUST_READ)
    );

    const IOobjectList objects(mesh, runTime.timeName());
    Info<< "shellScaleFields: fields of time " << runTime.timeName() << " from " << from
        << " to " << to << " m/s (ratio " << r << ")" << endl;
    label n = 0;
    n += scaleFields<volScalarField>(mesh, objects, r);
    n += scaleFields<volVectorField>(mesh, objects, r);
    n += scaleFields<surfaceScalarField>(mesh, objects, r);
    if (n == 0)
    {
        FatalErrorInFunction << "no volume or surface fields in " << runTime.timePath()
            << ": nothing to scale" << exit(FatalError);
    }
    Info<< "shellScaleFields: " << n << " fields" << nl << "End" << endl;
    return 0;
}


// ************************************************************************* //
