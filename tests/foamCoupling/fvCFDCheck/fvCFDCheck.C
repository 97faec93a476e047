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
    fvCFDCheck

Description
    Proves that one C++17 translation unit can hold what snapfoam's coupled
    solver will: fvCFD.H, the incompressible turbulence and transport
    headers, the forces function object and Eigen. At run time it reads the
    mesh of a case and prints its cell count and volume.

\*---------------------------------------------------------------------------*/

// Eigen first: fvCFD.H ends with 'using namespace Foam', whose names (vector,
// tensor, ...) would otherwise be visible inside Eigen's headers.
#include <Eigen/Dense>

#include "fvCFD.H"
#include "singlePhaseTransportModel.H"
#include "turbulentTransportModel.H"
#include "forces.H"
#include "dictionaryReading.H"

static_assert(__cplusplus >= 201703L, "snapfoam builds OpenFOAM code as C++17");

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

int main(int argc, char *argv[])
{
    argList::noParallel();

    #include "setRootCase.H"
    #include "createTime.H"
    #include "createMesh.H"

    const scalar volume = gSum(mesh.V());

    // Eigen and OpenFOAM side by side: the same volume, summed by Eigen
    Eigen::VectorXd cellVolumes(mesh.nCells());
    forAll(mesh.V(), celli)
    {
        cellVolumes(celli) = mesh.V()[celli];
    }

    Info<< "cells: " << mesh.nCells() << nl
        << "volume: " << volume << nl
        << "volume (Eigen): " << cellVolumes.sum() << nl
        << "turbulence model base: "
        << incompressible::turbulenceModel::typeName << nl
        << "forces function object: " << functionObjects::forces::typeName
        << nl << endl;

    Info<< "End" << nl << endl;

    return 0;
}


// ************************************************************************* //
