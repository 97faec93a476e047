/*---------------------------------------------------------------------------*\
  snapfoam: reduced shell model of a pre-stressed aileron coupled to OpenFOAM
-------------------------------------------------------------------------------
License
    This file is part of snapfoam, GPL-3.0-or-later (see the repository).

    SPDX-License-Identifier: GPL-3.0-or-later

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
        // optional Legendre factors, well conditioned for many terms:
        // p5 { xPower 2; yPower 0; coefficient 1; xLegendre 4; yLegendre 2; }
        //    = x^2 P_4(2x/Lx - 1) P_2(2y/Ly); a term that is a combination
        //    of those before it is refused
    }
    // Optional root switches (src/shell/model/Kinematics.hpp, docs/model.md);
    // absent: the perfect clamp, exactly the paper's model.
    support                       // the clamp's plates turn about the y axis:
    {                             // adds the coordinate phi (w += phi x, rad)
        rotationalStiffness 100;  // N m/rad, > 0
    }
    clamp                         // the root line on an elastic foundation
    {                             // (either entry or both):
        rootDisplacementStiffness 3e7;  // Pa (N/m per m of root): adds qc,
                                  // w += qc y^2/2 (root curvature, 1/m)
        rootSlopeStiffness 2e3;   // N/rad (N m/rad per m of root): adds qs,
                                  // w += qs x y^2/2 (1/m^2)
    }
    membrane     { airyOrder 8; }  // Legendre order of the Airy Ritz basis,
                                   // 0..30 (src/shell/model/ShellEnergyModel.hpp)
    surface                        // readSurfaceSettings: shellSurface and
    {                              // the shellForces function object
        model            largeRotation;  // largeRotation | shallow
        nx               80;             // cells along x (chordwise)
        ny               30;             // cells along y (whole span)
        curvatureGrading 0.5;            // [0, 1): 0 uniform in x
        mirrorY          no;             // yes: the case is the half y >= 0
                                         // (symmetry plane y = 0)
        thickness        0;              // 0: sheet (baffle); > 0: thin solid
        halfYOverlap     0.002;          // optional, m, < Ly/2 (mirrorY yes)
    }
    \endverbatim

    Ranges: besides the model's own checks (positive sizes and stiffness,
    a positive definite A, powers of x >= 2 unless a root switch restrains
    the term, ...), magnitudes beyond those
    a shell can have are refused with an error naming the key, because the
    quartic energy and the surface overflow (a floating point exception)
    long before 1e300: |Lx|, |Ly| <= 1e3 m; |h1|, |h2| <= 1e6 1/m;
    A11, D11 <= 1e20; |nu|, |nu12| <= 1e3; beta, gamma <= 1e6;
    E1, E2, G12 <= 1e15 Pa; plyThickness <= 1 m; |stacking| <= 360 degrees;
    |coefficient| <= 1e6; a state (readState) |q_j| <= maxStateMagnitude;
    rotationalStiffness, rootDisplacementStiffness, rootSlopeStiffness
    finite, > 0 and <= 1e15 (their units).

    The powers of the kinematics terms are at most maxPolynomialPower (30):
    x^a on [0, Lx] beyond that is not representable usefully in double
    precision, and the energy's quadrature grows with the powers.

    The surface sub-dictionary is the one source of the surface model and
    of mirrorY: the shellForces function object reads it here (and refuses
    its old controlDict entries surfaceModel and mirrorY), so that the
    surface meshed and the surface the forces are mapped onto are the same.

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
#include "surface/ShellSurface.hpp"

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

//- What the surface sub-dictionary of a shellProperties describes
struct shellSurfaceSettings
{
    ::snapfoam::shell::SurfaceModel model =
        ::snapfoam::shell::SurfaceModel::LargeRotation;
    word modelName = "largeRotation";
    label nx = 80;
    label ny = 30;
    scalar curvatureGrading = 0.5;
    bool mirrorY = false;
    scalar thickness = 0;
    scalar halfYOverlap = 0.002;
};

//- Largest power of x or y in a kinematics term
constexpr label maxPolynomialPower = 30;

//- Largest |q_j| of a state (readState)
constexpr scalar maxStateMagnitude = 1e8;

//- Largest surface grid nx*ny (the aileron's is 80 x 30)
constexpr label maxSurfaceCells = 1000000;

//- Largest Legendre order of the Airy basis (ShellEnergyModel's range)
constexpr label maxAiryOrder = 30;

//- The dictionary constant/<name> of the case (MUST_READ, not written back)
IOdictionary readConstantDictionary(const Time& runTime, const word& name);

//- Read and validate; FatalIOError on any problem
shellModelInputs readShellModel(const dictionary& dict);

//- The sub-dictionary surface of shellDict (a shellProperties), checked
//- against the planform; FatalIOError naming any missing or invalid key
shellSurfaceSettings readSurfaceSettings
(
    const dictionary& shellDict,
    const ::snapfoam::shell::Planform& planform
);

//- A non-negative integer entry
label readNonNegativeLabel(const dictionary& dict, const word& key);

//- The sub-dictionary key of dict, FatalIOError naming it when missing
const dictionary& requireSubDict(const dictionary& dict, const word& key);

//- The state vector q from a dictionary entry `q (...)`, checked against
//- the number of coordinates of the kinematics
scalarList readState(const dictionary& dict, const word& key, label size);

//- A half case (mirrorY yes: the symmetry plane y = 0) holds only states
//- symmetric in y: FatalError naming the first coordinate of a term odd in y
//- whose largest displacement over the planform, |q_j c_j| Lx^a (Ly/2)^b,
//- exceeds 1e-9 Lx (round-off of a symmetric solve stays far below; source:
//- where q came from, for the message). The generalised forces of such terms
//- are zero on the half case, which is exact only while the shape is
//- symmetric.
void requireSymmetricForMirror
(
    const ::snapfoam::shell::Kinematics& kinematics,
    const ::snapfoam::shell::Planform& planform,
    const scalarList& q,
    bool mirrorY,
    const std::string& source
);

} // End namespace shellCoupling
} // End namespace Foam

#endif

// ************************************************************************* //
