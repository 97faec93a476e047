/*---------------------------------------------------------------------------*\
  snapfoam: reduced shell model of a pre-stressed aileron coupled to OpenFOAM
-------------------------------------------------------------------------------
License
    This file is part of snapfoam, GPL-3.0-or-later (see the repository).

    SPDX-License-Identifier: GPL-3.0-or-later
\*---------------------------------------------------------------------------*/

#include "shellModelDictionary.H"

#include "dictionaryReading.H"
#include "error.H"

#include "core/Error.hpp"

#include <cmath>
#include <string>
#include <vector>

namespace sh = ::snapfoam::shell;

// * * * * * * * * * * * * * * * Global Functions  * * * * * * * * * * * * * //

Foam::IOdictionary Foam::shellCoupling::readConstantDictionary
(
    const Time& runTime,
    const word& name
)
{
    return IOdictionary
    (
        IOobject(name, runTime.constant(), runTime, IOobject::MUST_READ, IOobject::NO_WRITE)
    );
}


const Foam::dictionary& Foam::shellCoupling::requireSubDict
(
    const dictionary& dict,
    const word& key
)
{
    const dictionary* sub = dict.findDict(key);
    if (!sub)
    {
        FatalIOErrorInFunction(dict)
            << "Missing sub-dictionary '" << key << "' in " << dict.name()
            << nl << exit(FatalIOError);
    }
    return *sub;
}


Foam::label Foam::shellCoupling::readNonNegativeLabel
(
    const dictionary& dict,
    const word& key
)
{
    const scalar v = readFiniteScalar(dict, key);
    if (v < 0 || v != std::floor(v) || v > scalar(labelMax))
    {
        FatalIOErrorInFunction(dict)
            << "Entry '" << key << "' in " << dict.name()
            << ": value " << v << " is not a non-negative integer" << nl
            << exit(FatalIOError);
    }
    return label(v);
}


Foam::scalarList Foam::shellCoupling::readState
(
    const dictionary& dict,
    const word& key,
    label size
)
{
    const scalarList q = readScalarList(dict, key);
    if (q.size() != size)
    {
        FatalIOErrorInFunction(dict)
            << "Entry '" << key << "' in " << dict.name() << " has "
            << q.size() << " values, the kinematics has " << size
            << " coordinates" << nl << exit(FatalIOError);
    }
    forAll(q, j)
    {
        if (!(std::abs(q[j]) <= maxStateMagnitude))
        {
            FatalIOErrorInFunction(dict)
                << "Entry '" << key << "' in " << dict.name() << ": value "
                << j << " is " << q[j] << ", out of range (|q_j| <= "
                << maxStateMagnitude << "; larger states overflow the"
                << " shell model)" << nl << exit(FatalIOError);
        }
    }
    return q;
}


namespace
{

// A shell-library InputError as a FatalIOError on the dictionary it came from
[[noreturn]] void fail(const Foam::dictionary& dict, const std::string& what)
{
    FatalIOErrorInFunction(dict)
        << "Invalid shell model in " << dict.name() << ": " << what.c_str()
        << Foam::nl << Foam::exit(Foam::FatalIOError);
    std::abort();
}

// The value, if its magnitude is within the range the shell model is
// evaluated in without overflow (see shellModelDictionary.H, "Ranges")
Foam::scalar bounded
(
    const Foam::dictionary& dict,
    const char* key,
    const Foam::scalar value,
    const Foam::scalar limit,
    const char* unit
)
{
    if (!(std::abs(value) <= limit))
    {
        FatalIOErrorInFunction(dict)
            << "Entry '" << key << "' in " << dict.name() << ": value "
            << value << " is out of range (|" << key << "| <= " << limit
            << ' ' << unit << "; larger values overflow the shell model)"
            << Foam::nl << Foam::exit(Foam::FatalIOError);
    }
    return value;
}

sh::Stiffness readStiffness(const Foam::dictionary& dict)
{
    using namespace Foam::shellCoupling;
    const Foam::word model = readWord
    (
        dict, "model", Foam::wordList({"normalised", "laminate"})
    );
    try
    {
        if (model == "normalised")
        {
            return sh::Stiffness::fromNormalised
            (
                bounded(dict, "A11", readPositiveScalar(dict, "A11"), 1e20, "N/m"),
                bounded(dict, "D11", readPositiveScalar(dict, "D11"), 1e20, "N m"),
                bounded(dict, "nu", readFiniteScalar(dict, "nu"), 1e3, ""),
                bounded(dict, "beta", readPositiveScalar(dict, "beta"), 1e6, ""),
                bounded(dict, "gamma", readPositiveScalar(dict, "gamma"), 1e6, "")
            );
        }
        if (model == "laminate")
        {
            sh::PlyProperties ply;
            ply.E1 = bounded(dict, "E1", readPositiveScalar(dict, "E1"), 1e15, "Pa");
            ply.E2 = bounded(dict, "E2", readPositiveScalar(dict, "E2"), 1e15, "Pa");
            ply.G12 = bounded(dict, "G12", readPositiveScalar(dict, "G12"), 1e15, "Pa");
            ply.nu12 = bounded(dict, "nu12", readFiniteScalar(dict, "nu12"), 1e3, "");
            const Foam::scalarList angles = readScalarList(dict, "stacking");
            for (const Foam::scalar a : angles)
            {
                bounded(dict, "stacking", a, 360, "degrees");
            }
            return sh::stiffnessFromLaminate
            (
                ply,
                bounded(dict, "plyThickness", readPositiveScalar(dict, "plyThickness"), 1, "m"),
                std::vector<double>(angles.begin(), angles.end())
            );
        }
    }
    catch (const sh::InputError& e)
    {
        fail(dict, e.what());
    }
    FatalIOErrorInFunction(dict)
        << "Unknown stiffness model '" << model << "' in " << dict.name()
        << " (valid: normalised, laminate)" << Foam::nl
        << Foam::exit(Foam::FatalIOError);
    std::abort();
}

// The optional root switches support {} and clamp {} of a shellProperties
// (absent: the perfect clamp). Every entry given is a finite stiffness > 0,
// at most 1e15 in its unit (a rigid root is the switch left out).
sh::RootRestraints readRootRestraints(const Foam::dictionary& dict)
{
    using namespace Foam::shellCoupling;
    sh::RootRestraints r;
    if (const Foam::dictionary* support = dict.findDict("support"))
    {
        r.supportRotationalStiffness = bounded
        (
            *support, "rotationalStiffness",
            readPositiveScalar(*support, "rotationalStiffness"), 1e15, "N m/rad"
        );
        // as in clamp {}: a misspelt or misplaced entry is an error, not ignored
        for (const Foam::entry& e : *support)
        {
            if (e.keyword() != "rotationalStiffness")
            {
                FatalIOErrorInFunction(*support)
                    << "Unknown entry '" << e.keyword() << "' in " << support->name()
                    << " (valid: rotationalStiffness <N m/rad>)"
                    << Foam::nl << Foam::exit(Foam::FatalIOError);
            }
        }
    }
    else if (dict.found("support", Foam::keyType::LITERAL))
    {
        FatalIOErrorInFunction(dict)
            << "Entry 'support' in " << dict.name()
            << " must be a sub-dictionary { rotationalStiffness <N m/rad>; }"
            << Foam::nl << Foam::exit(Foam::FatalIOError);
    }
    if (const Foam::dictionary* clamp = dict.findDict("clamp"))
    {
        if (clamp->found("rootDisplacementStiffness", Foam::keyType::LITERAL))
        {
            r.rootDisplacementStiffness = bounded
            (
                *clamp, "rootDisplacementStiffness",
                readPositiveScalar(*clamp, "rootDisplacementStiffness"), 1e15, "Pa"
            );
        }
        if (clamp->found("rootSlopeStiffness", Foam::keyType::LITERAL))
        {
            r.rootSlopeStiffness = bounded
            (
                *clamp, "rootSlopeStiffness",
                readPositiveScalar(*clamp, "rootSlopeStiffness"), 1e15, "N/rad"
            );
        }
        for (const Foam::entry& e : *clamp)
        {
            const Foam::word& key = e.keyword();
            if (key != "rootDisplacementStiffness" && key != "rootSlopeStiffness")
            {
                FatalIOErrorInFunction(*clamp)
                    << "Unknown entry '" << key << "' in " << clamp->name()
                    << " (valid: rootDisplacementStiffness <Pa>, rootSlopeStiffness <N/rad>)"
                    << Foam::nl << Foam::exit(Foam::FatalIOError);
            }
        }
        if (!r.rootDisplacementStiffness && !r.rootSlopeStiffness)
        {
            FatalIOErrorInFunction(*clamp)
                << "Sub-dictionary " << clamp->name() << " is empty: give"
                << " rootDisplacementStiffness <Pa> and/or rootSlopeStiffness"
                << " <N/rad>, or leave clamp out for the perfect clamp"
                << Foam::nl << Foam::exit(Foam::FatalIOError);
        }
    }
    else if (dict.found("clamp", Foam::keyType::LITERAL))
    {
        FatalIOErrorInFunction(dict)
            << "Entry 'clamp' in " << dict.name() << " must be a sub-dictionary"
            << " { rootDisplacementStiffness <Pa>; rootSlopeStiffness <N/rad>; }"
            << Foam::nl << Foam::exit(Foam::FatalIOError);
    }
    return r;
}

sh::Kinematics readKinematics
(
    const Foam::dictionary& dict,
    const sh::RootRestraints& restraints,
    const sh::Planform& planform
)
{
    using namespace Foam::shellCoupling;
    std::vector<sh::PolynomialTerm> terms;
    for (const Foam::entry& e : dict)
    {
        if (!e.isDict())
        {
            FatalIOErrorInFunction(dict)
                << "Entry '" << e.keyword() << "' in " << dict.name()
                << " must be a sub-dictionary { xPower; yPower; coefficient; }"
                << " (optionally xLegendre; yLegendre;)"
                << Foam::nl << Foam::exit(Foam::FatalIOError);
        }
        const Foam::dictionary& t = e.dict();
        sh::PolynomialTerm term;
        term.name = e.keyword();
        // The powers a, b (required) and the optional Legendre factors
        // P_n(2x/Lx - 1), P_m(2y/Ly): the same functions as the monomials of
        // those degrees, in well-conditioned coordinates.
        const std::pair<const char*, int*> integers[] =
        {
            {"xPower", &term.xPower}, {"yPower", &term.yPower},
            {"xLegendre", &term.xLegendre}, {"yLegendre", &term.yLegendre}
        };
        for (const auto& [key, target] : integers)
        {
            const bool optional = target == &term.xLegendre || target == &term.yLegendre;
            if (optional && !t.found(key, Foam::keyType::LITERAL)) continue;
            const Foam::label value = readNonNegativeLabel(t, key);
            if (value > maxPolynomialPower)
            {
                FatalIOErrorInFunction(t)
                    << "Entry '" << key << "' in " << t.name() << ": value "
                    << value << " is above " << maxPolynomialPower
                    << (optional ? " (the largest degree of a Legendre factor)"
                                 : " (the largest power of a kinematics term)")
                    << Foam::nl << Foam::exit(Foam::FatalIOError);
            }
            *target = int(value);
        }
        term.coefficient =
            bounded(t, "coefficient", readFiniteScalar(t, "coefficient"), 1e6, "");
        terms.push_back(term);
    }
    try
    {
        return sh::Kinematics::withRoot(terms, restraints, planform);
    }
    catch (const sh::InputError& e)
    {
        fail(dict, e.what());
    }
}

} // End anonymous namespace


Foam::shellCoupling::shellModelInputs Foam::shellCoupling::readShellModel
(
    const dictionary& dict
)
{
    shellModelInputs in;
    const dictionary& planform = requireSubDict(dict, "planform");
    in.parameters.planform.Lx =
        bounded(planform, "Lx", readPositiveScalar(planform, "Lx"), 1e3, "m");
    in.parameters.planform.Ly =
        bounded(planform, "Ly", readPositiveScalar(planform, "Ly"), 1e3, "m");
    const dictionary& natural = requireSubDict(dict, "naturalShape");
    in.parameters.natural.h1 =
        bounded(natural, "h1", readFiniteScalar(natural, "h1"), 1e6, "1/m");
    in.parameters.natural.h2 =
        bounded(natural, "h2", readFiniteScalar(natural, "h2"), 1e6, "1/m");
    in.parameters.stiffness = readStiffness(requireSubDict(dict, "stiffness"));
    in.kinematics =
        readKinematics
        (
            requireSubDict(dict, "kinematics"),
            readRootRestraints(dict),
            in.parameters.planform
        );
    const dictionary& membrane = requireSubDict(dict, "membrane");
    const label airyOrder = readNonNegativeLabel(membrane, "airyOrder");
    if (airyOrder > maxAiryOrder)
    {
        FatalIOErrorInFunction(membrane)
            << "Entry 'airyOrder' in " << membrane.name() << ": value "
            << airyOrder << " is above " << maxAiryOrder
            << " (Legendre order of the Airy basis, 0.." << maxAiryOrder
            << ")" << nl << exit(FatalIOError);
    }
    in.airyOrder = int(airyOrder);
    try
    {
        in.parameters.validate();
    }
    catch (const sh::InputError& e)
    {
        fail(dict, e.what());
    }
    return in;
}


Foam::shellCoupling::shellSurfaceSettings
Foam::shellCoupling::readSurfaceSettings
(
    const dictionary& shellDict,
    const ::snapfoam::shell::Planform& planform
)
{
    const dictionary& dict = requireSubDict(shellDict, "surface");

    shellSurfaceSettings s;
    s.modelName =
        readWord(dict, "model", wordList({"largeRotation", "shallow"}));
    s.model =
        s.modelName == "shallow"
      ? sh::SurfaceModel::Shallow
      : sh::SurfaceModel::LargeRotation;

    s.nx = readPositiveLabel(dict, "nx");
    s.ny = readPositiveLabel(dict, "ny");
    // The surface grid is nx x ny cells (and the self-intersection test a
    // search over them): a bound keeps a typo from exhausting memory
    if (scalar(s.nx)*scalar(s.ny) > maxSurfaceCells)
    {
        FatalIOErrorInFunction(dict)
            << "Entries 'nx' " << s.nx << " and 'ny' " << s.ny << " in "
            << dict.name() << ": " << scalar(s.nx)*scalar(s.ny)
            << " cells, more than " << maxSurfaceCells << nl
            << exit(FatalIOError);
    }

    s.curvatureGrading = readFiniteScalar(dict, "curvatureGrading");
    if (s.curvatureGrading < 0 || s.curvatureGrading >= 1)
    {
        FatalIOErrorInFunction(dict)
            << "Entry 'curvatureGrading' in " << dict.name() << ": value "
            << s.curvatureGrading << " is not in [0, 1)" << nl
            << exit(FatalIOError);
    }

    s.mirrorY = readSwitch(dict, "mirrorY");

    s.thickness = readFiniteScalar(dict, "thickness");
    if (s.thickness < 0)
    {
        FatalIOErrorInFunction(dict)
            << "Entry 'thickness' in " << dict.name() << ": value "
            << s.thickness << " is negative" << nl << exit(FatalIOError);
    }
    if (s.mirrorY && s.thickness > 0)
    {
        FatalIOErrorInFunction(dict)
            << "Entries 'mirrorY' yes and 'thickness' " << s.thickness
            << " in " << dict.name() << ": the half shell is written as a"
            << " sheet only (use thickness 0)" << nl << exit(FatalIOError);
    }

    if (dict.found("halfYOverlap", keyType::LITERAL))
    {
        s.halfYOverlap = readPositiveScalar(dict, "halfYOverlap");
    }
    if (s.halfYOverlap >= 0.5*planform.Ly)
    {
        FatalIOErrorInFunction(dict)
            << "Entry 'halfYOverlap' in " << dict.name() << ": value "
            << s.halfYOverlap << " is not below Ly/2 = " << 0.5*planform.Ly
            << nl << exit(FatalIOError);
    }
    return s;
}

void Foam::shellCoupling::requireSymmetricForMirror
(
    const ::snapfoam::shell::Kinematics& kinematics,
    const ::snapfoam::shell::Planform& planform,
    const scalarList& q,
    const bool mirrorY,
    const std::string& source
)
{
    if (!mirrorY) return;
    forAll(q, j)
    {
        const ::snapfoam::shell::PolynomialTerm& t = kinematics.term(int(j));
        // A bound of |term| on the planform (|P_n| <= 1 on [-1, 1]).
        const scalar amplitude = std::abs(q[j]*t.coefficient)
            *std::pow(planform.Lx, t.xPower)*std::pow(0.5*planform.Ly, t.yPower);
        if (t.oddInY() && !(amplitude <= 1e-9*planform.Lx))
        {
            FatalErrorInFunction
                << "State " << source.c_str() << ": coordinate " << t.name.c_str()
                << " = " << q[j] << " (term " << t.describe().c_str()
                << ", odd in y) makes the shell asymmetric, but the surface"
                << " sub-dictionary of shellProperties has mirrorY yes (a half"
                << " case with a symmetry plane at y = 0): mesh the whole span"
                << " (mirrorY no) for asymmetric states" << nl << exit(FatalError);
        }
    }
}

// ************************************************************************* //
