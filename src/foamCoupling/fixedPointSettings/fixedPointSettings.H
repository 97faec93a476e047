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

Namespace
    Foam::shellCoupling

Description
    The settings of the coupled shell update (snapfoam::shell::
    ShellCouplingIteration and its FixedPointAccelerator), read from one
    place for both coupling schemes that iterate: apps/shellSimpleFoam
    (movingMesh; system/shellCoupling, which #includes system/velocityLoop)
    and apps/shellCouplingUpdate (the velocity loop's fixedPoint; system/
    velocityLoop itself). The entries are system/velocityLoop's:

    \verbatim
    accelerator         aitken;  // constant | aitken | IQN-ILS (the scaled load)
    maxColumns          8;       // IQN-ILS: secant pairs kept, >= 1
    initialRelaxation   0.5;     // the first step's factor, (0, 1]
    fixedPointTolerance 0.05;    // converged: scaled |G(q) - q| below it, <= 10
    loadIncrements      20;      // shell steps' continuation cap, 1..10000
    minimiser           newton;  // newton | lbfgs
    \endverbatim

    Every entry is required; a bad one is a FatalIOError naming it and the
    dictionary. The bounds are scripts/snapfoamloop/config.py's (the driver
    reads the same entries), stated here too so that a case run without the
    driver is held to them. The fold and divergence rules (foldAccept,
    foldApproach, maxApproach, divergenceFactor) are CouplingOptions'
    defaults: not settings of a case.

SourceFiles
    fixedPointSettings.C

\*---------------------------------------------------------------------------*/

#ifndef snapfoam_fixedPointSettings_H
#define snapfoam_fixedPointSettings_H

#include "coupling/FixedPointAccelerator.hpp"
#include "coupling/ShellCouplingIteration.hpp"

#include "dictionary.H"
#include "word.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace shellCoupling
{

//- The settings of the coupled update (see the description above)
struct fixedPointSettings
{
    word accelerator;
    ::snapfoam::shell::AcceleratorOptions acceleratorOptions;
    ::snapfoam::shell::CouplingOptions options;
    word minimiser;
};

//- Read and check them from `dict` (FatalIOError naming the entry)
fixedPointSettings readFixedPointSettings(const dictionary& dict);

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace shellCoupling
} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
