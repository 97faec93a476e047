/*---------------------------------------------------------------------------*\
  snapfoam: reduced shell model of a pre-stressed aileron coupled to OpenFOAM
-------------------------------------------------------------------------------
License
    This file is part of snapfoam, GPL-3.0-or-later (see the repository).

Namespace
    Foam::shellCoupling

Description
    Reads the reduced shell model (constant/shellProperties) into the plain
    C++ types of the shell library, with a FatalIOError naming any missing or
    invalid key. One reader for every utility and function object, so that
    they all see the same shell.

Usage
    \verbatim
    planform     { Lx 0.33; Ly 0.15; }              // m
    naturalShape { h1 15.625; h2 0; }               // 1/m
    stiffness
    {
        model   normalised;       // normalised | laminate
        A11     4.59e7;           // N/m
        D11     3.82;             // N m
        nu      0.851;
        beta    1;
        gamma   0.858;
        // model laminate: E1 E2 G12 nu12 (Pa), plyThickness (m),
        //                 stacking (-45 45 ...) (degrees, bottom up)
    }
    kinematics                    // w = sum q_j c_j x^a y^b, in this order
    {
        q1 { xPower 2; yPower 0; coefficient 0.5; }
        q3 { xPower 3; yPower 0; coefficient 0.16666666666666667; }
        q4 { xPower 2; yPower 2; coefficient 0.5; }
    }
    membrane     { airyOrder 8; }  // Legendre order of the Airy Ritz basis
    \endverbatim

SourceFiles
    shellModelDictionary.C

\*---------------------------------------------------------------------------*/

#ifndef snapfoam_shellModelDictionary_H
#define snapfoam_shellModelDictionary_H

#include "dictionary.H"
#include "IOdictionary.H"
#include "scalarList.H"
#include "Time.H"

#include "model/Kinematics.hpp"
#include "model/ShellParameters.hpp"

namespace Foam
{
namespace shellCoupling
{

//- What a shellProperties dictionary describes
struct shellModelInputs
{
    ::snapfoam::shell::ShellParameters parameters;
    ::snapfoam::shell::Kinematics kinematics =
        ::snapfoam::shell::Kinematics::paperAnsatz();
    int airyOrder = 8;
};

//- The dictionary constant/<name> of the case (MUST_READ, not written back)
IOdictionary readConstantDictionary(const Time& runTime, const word& name);

//- Read and validate; FatalIOError on any problem
shellModelInputs readShellModel(const dictionary& dict);

//- A non-negative integer entry
label readNonNegativeLabel(const dictionary& dict, const word& key);

//- The sub-dictionary key of dict, FatalIOError naming it when missing
const dictionary& requireSubDict(const dictionary& dict, const word& key);

//- The state vector q from a dictionary entry `q (...)`, checked against
//- the number of coordinates of the kinematics
scalarList readState(const dictionary& dict, const word& key, label size);

} // End namespace shellCoupling
} // End namespace Foam

#endif

// ************************************************************************* //
