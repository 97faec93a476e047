/*---------------------------------------------------------------------------*\
  snapfoam: reduced shell model of a pre-stressed aileron coupled to OpenFOAM
-------------------------------------------------------------------------------
License
    This file is part of snapfoam.

    snapfoam is free software: you can redistribute it and/or modify it
    under the terms of the GNU General Public License as published by the
    Free Software Foundation, either version 3 of the License, or (at your
    option) any later version.

    snapfoam is distributed in the hope that it will be useful, but WITHOUT
    ANY WARRANTY; without even the implied warranty of MERCHANTABILITY or
    FITNESS FOR A PARTICULAR PURPOSE.  See the GNU General Public License
    for more details.

    You should have received a copy of the GNU General Public License
    along with snapfoam.  If not, see <https://www.gnu.org/licenses/>.

    SPDX-License-Identifier: GPL-3.0-or-later

Application
    shellSurface

Group
    snapfoam utilities

Description
    Writes the mid-surface of the reduced shell for one state q as
    constant/triSurface/shell.stl (for snappyHexMesh; ASCII, solid "shell",
    or binary with -binary) and constant/triSurface/shell.vtp (ParaView),
    after checking that the surface does not intersect itself (a
    self-intersecting surface is a FatalError).

    The shell model is read from constant/shellProperties (see
    src/foamCoupling/shellModelDictionary/shellModelDictionary.H), plus its
    sub-dictionary (Foam::shellCoupling::readSurfaceSettings, the reader the
    shellForces function object uses too: one source of model and mirrorY)

    \verbatim
    surface
    {
        model            largeRotation;  // largeRotation | shallow
        nx               80;             // cells along x (chordwise)
        ny               30;             // cells along y (whole span)
        curvatureGrading 0.5;            // [0, 1): 0 uniform in x
        mirrorY          no;             // yes: the case is the half y >= 0
                                         // (symmetry plane y = 0)
        thickness        0;              // 0: sheet (baffle); > 0: thin solid
        halfYOverlap     0.002;          // optional, m (used by mirrorY yes)
    }
    \endverbatim

    Other sub-dictionaries of shellProperties (e.g. equilibria) are ignored.

    The state q is, in this order of precedence:
      -q '(q1 q3 q4)'  on the command line,
      -unloaded        the stable unloaded equilibrium (computed),
      otherwise        the entry `q (...)` of constant/shellState.
    -writeState writes the q used to constant/shellState.

    mirrorY yes writes only y in [-halfYOverlap, Ly/2] (the part of the
    sheet on the y >= 0 side of a symmetry plane at y = 0, with a small
    overlap so that the sheet crosses the plane cleanly); ny is then scaled
    to the range. Sheets only (thickness 0). mirrorY means what it means for
    the shellForces function object, which reads the same entry: only the
    half y >= 0 of the y-symmetric shell is in the flow case.

    -halfY is kept for old scripts and only asserts mirrorY yes: given while
    the surface dictionary says mirrorY no it is a FatalError (it can no
    longer make the surface written disagree with the forces' mirroring).

Usage
    shellSurface [-case dir] [-q '(q1 q3 q4)' | -unloaded] [-writeState]
                 [-binary] [-halfY]

\*---------------------------------------------------------------------------*/

#include "argList.H"
#include "Time.H"
#include "IOdictionary.H"
#include "OSspecific.H"
#include "scalarList.H"

#include "dictionaryReading.H"
#include "shellModelDictionary.H"
#include "spanRangeMesh.H"

#include "equilibria/Equilibria.hpp"
#include "core/Error.hpp"
#include "model/ShellEnergyModel.hpp"
#include "surface/ShellSurface.hpp"
#include "surface/ShellSurfaceMesh.hpp"
#include "surface/SurfaceWriters.hpp"

#include <Eigen/Core>
#include <cmath>
#include <string>

using namespace Foam;

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace
{

Eigen::VectorXd toEigen(const scalarList& list)
{
    Eigen::VectorXd v(list.size());
    forAll(list, i)
    {
        v[i] = list[i];
    }
    return v;
}


scalarList toList(const Eigen::VectorXd& v)
{
    scalarList list(v.size());
    forAll(list, i)
    {
        list[i] = v[i];
    }
    return list;
}


//- The stable unloaded equilibrium
Eigen::VectorXd unloadedState(const shellCoupling::shellModelInputs& in)
{
    namespace sh = ::snapfoam::shell;
    const sh::ShellEnergyModel energy(in.parameters, in.kinematics, in.airyOrder);
    const sh::EquilibriumFinder finder(energy);
    const sh::EquilibriumSet set =
        finder.solve(Eigen::VectorXd::Zero(energy.size()));

    const sh::Equilibrium* best = nullptr;
    label nStable = 0;
    for (const sh::Equilibrium& e : set.equilibria)
    {
        if (!e.stable) continue;
        ++nStable;
        if (!best || e.energy < best->energy) best = &e;
    }
    Info<< "Unloaded equilibria: " << label(set.equilibria.size())
        << " (" << nStable << " stable)" << nl;
    if (!best)
    {
        FatalErrorInFunction
            << "The shell has no stable unloaded equilibrium ("
            << label(set.equilibria.size()) << " equilibria, "
            << set.candidates << " candidates)" << nl << exit(FatalError);
    }
    if (nStable > 1)
    {
        WarningInFunction
            << nStable << " stable unloaded equilibria: taking the one of"
            << " lowest energy" << nl;
    }
    return best->q;
}

} // End anonymous namespace


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

int main(int argc, char *argv[])
{
    namespace sh = ::snapfoam::shell;

    argList::addNote
    (
        "Writes the shell mid-surface for a state q as"
        " constant/triSurface/shell.stl and shell.vtp (see"
        " constant/shellProperties, sub-dictionary surface)"
    );
    argList::noParallel();
    argList::addOption
    (
        "q",
        "(q1 q3 q4)",
        "The state (overrides constant/shellState)"
    );
    argList::addBoolOption
    (
        "unloaded",
        "Use the stable unloaded equilibrium (computed)"
    );
    argList::addBoolOption
    (
        "writeState",
        "Write the state used to constant/shellState"
    );
    argList::addBoolOption("binary", "Write a binary STL (default ASCII)");
    argList::addBoolOption
    (
        "halfY",
        "Deprecated: asserts mirrorY yes in constant/shellProperties surface {}"
        " (the half y >= 0 is written by that entry; an error if mirrorY no)"
    );

    #include "setRootCase.H"
    #include "createTime.H"

    const IOdictionary shellProperties =
        shellCoupling::readConstantDictionary(runTime, "shellProperties");

    const shellCoupling::shellModelInputs in =
        shellCoupling::readShellModel(shellProperties);
    const sh::Planform& planform = in.parameters.planform;
    const shellCoupling::shellSurfaceSettings surf =
        shellCoupling::readSurfaceSettings(shellProperties, planform);
    const label nq = in.kinematics.size();

    // One source: constant/shellProperties surface { mirrorY }
    const bool halfY = surf.mirrorY;
    if (args.found("halfY") && !surf.mirrorY)
    {
        FatalErrorInFunction
            << "Option -halfY contradicts entry 'mirrorY' no in the surface"
            << " sub-dictionary of " << shellProperties.objectPath()
            << ": the half shell is set there (mirrorY yes), for shellSurface"
            << " and the shellForces function object alike; drop -halfY or"
            << " set mirrorY yes" << nl << exit(FatalError);
    }
    if (args.found("halfY"))
    {
        Info<< "Option -halfY is redundant (mirrorY yes in the surface"
            << " sub-dictionary of " << shellProperties.objectPath()
            << " writes the half y >= 0); it will be removed" << nl;
    }
    if (args.found("q") && args.found("unloaded"))
    {
        FatalErrorInFunction
            << "Options -q and -unloaded exclude each other" << nl
            << exit(FatalError);
    }

    // The state
    Eigen::VectorXd q;
    word source;
    if (args.found("q"))
    {
        const scalarList list = args.getList<scalar>("q");
        if (list.size() != nq)
        {
            FatalErrorInFunction
                << "Option -q has " << list.size() << " values, the kinematics"
                << " has " << nq << " coordinates" << nl << exit(FatalError);
        }
        forAll(list, i)
        {
            if (!std::isfinite(list[i]))
            {
                FatalErrorInFunction
                    << "Option -q: value " << i << " is not finite" << nl
                    << exit(FatalError);
            }
        }
        q = toEigen(list);
        source = "option -q";
    }
    else if (args.found("unloaded"))
    {
        try
        {
            q = unloadedState(in);
        }
        catch (const std::exception& e)
        {
            FatalErrorInFunction
                << "Unloaded equilibrium: " << e.what() << nl
                << exit(FatalError);
        }
        source = "unloaded equilibrium";
    }
    else
    {
        const IOdictionary shellState =
            shellCoupling::readConstantDictionary(runTime, "shellState");
        q = toEigen(shellCoupling::readState(shellState, "q", nq));
        source = shellState.objectPath();
    }

    shellCoupling::requireSymmetricForMirror
    (
        in.kinematics, planform, toList(q), surf.mirrorY, std::string(source)
    );

    Info<< "State q (" << source.c_str() << "):";
    for (label j = 0; j < nq; ++j)
    {
        Info<< ' ' << in.kinematics.term(j).name.c_str() << " = " << q[j];
    }
    Info<< nl;

    if (args.found("writeState"))
    {
        IOdictionary stateDict
        (
            IOobject
            (
                "shellState",
                runTime.constant(),
                runTime,
                IOobject::NO_READ,
                IOobject::NO_WRITE,
                false
            )
        );
        stateDict.note() = "state q of the shell (" + source + ")";
        stateDict.add("q", toList(q));
        // Full precision whatever the case's writePrecision
        const unsigned oldPrecision = IOstream::defaultPrecision();
        IOstream::defaultPrecision(17);
        stateDict.regIOobject::write();
        IOstream::defaultPrecision(oldPrecision);
        Info<< "Wrote " << stateDict.objectPath() << nl;
    }

    const fileName dir = runTime.path()/runTime.constant()/"triSurface";
    const fileName stlFile = dir/"shell.stl";
    const fileName vtpFile = dir/"shell.vtp";

    try
    {
        const sh::ShellSurface surface(in.kinematics, planform, surf.model);
        const sh::SurfaceState state = surface.state(q);

        // Self-intersection of the whole sheet, on the grid of the output
        const std::optional<std::string> hit =
            surface.findSelfIntersection(q, int(surf.nx), int(surf.ny));
        if (hit)
        {
            FatalErrorInFunction
                << "The surface of state q = " << toList(q) << " ("
                << surf.modelName << " model) is not valid: "
                << hit->c_str() << nl << exit(FatalError);
        }
        Info<< "Self-intersection check (" << surf.nx << " x " << surf.ny
            << " grid): none" << nl;

        sh::ShellMesh mesh;
        if (halfY)
        {
            const scalar yMin = -surf.halfYOverlap;
            const scalar yMax = 0.5*planform.Ly;
            const int nyHalf = std::max
            (
                1,
                int(std::ceil(surf.ny*(yMax - yMin)/planform.Ly - 1e-9))
            );
            mesh = shellSurfaceTools::spanRangeSheet
            (
                state, int(surf.nx), nyHalf, surf.curvatureGrading, yMin, yMax
            );
            Info<< "Half span: material y in [" << yMin << ", " << yMax
                << "], " << surf.nx << " x " << nyHalf << " cells" << nl;
        }
        else
        {
            sh::ShellMeshOptions options;
            options.nx = int(surf.nx);
            options.ny = int(surf.ny);
            options.curvatureGrading = surf.curvatureGrading;
            options.thickness = surf.thickness;
            options.rejectSelfIntersection = surf.thickness > 0;
            mesh = sh::buildShellMesh(state, options);
        }
        // The mesh actually written (a thin solid may fold where the sheet
        // does not)
        if (const auto meshHit = sh::findMeshSelfIntersection(mesh))
        {
            FatalErrorInFunction
                << "The written surface is not valid: " << meshHit->c_str()
                << nl << exit(FatalError);
        }

        mkDir(dir);
        if (args.found("binary"))
        {
            sh::writeStlBinary(stlFile, mesh, "shell");
        }
        else
        {
            sh::writeStlAscii(stlFile, mesh, "shell");
        }
        sh::writeVtp(vtpFile, mesh, state, runTime.value());

        // Bounding box and tip, to check the domain around it
        Eigen::Vector3d lo = Eigen::Vector3d::Constant(GREAT);
        Eigen::Vector3d hi = Eigen::Vector3d::Constant(-GREAT);
        for (const auto v : mesh.vertices())
        {
            const auto& p = mesh.point(v);
            const Eigen::Vector3d e(p.x(), p.y(), p.z());
            lo = lo.cwiseMin(e);
            hi = hi.cwiseMax(e);
        }
        const Eigen::Vector3d tip = state.centreline(planform.Lx);

        Info<< "Surface: " << surf.modelName << " model, "
            << label(mesh.number_of_faces()) << " triangles, "
            << label(mesh.number_of_vertices()) << " points"
            << (halfY ? ", half span (symmetry plane y = 0)" : "") << nl
            << "    bounding box (" << lo[0] << ' ' << lo[1] << ' ' << lo[2]
            << ") (" << hi[0] << ' ' << hi[1] << ' ' << hi[2] << ")" << nl
            << "    centreline tip (" << tip[0] << ' ' << tip[1] << ' '
            << tip[2] << "), tip angle "
            << state.theta(planform.Lx)*180/M_PI << " deg" << nl
            << "Wrote " << stlFile
            << (args.found("binary") ? " (binary)" : " (ASCII)") << nl
            << "Wrote " << vtpFile << nl;
    }
    catch (const sh::InputError& e)
    {
        FatalErrorInFunction
            << "Shell surface: " << e.what() << nl << exit(FatalError);
    }

    Info<< nl << "End" << nl;
    return 0;
}


// ************************************************************************* //
