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

Class
    Foam::functionObjects::shellForces

Group
    grpForcesFunctionObjects

Description
    Pressure force on the reduced shell (the sheet of a baffle) and its
    generalised forces F_j = sum_faces p Sf . dS/dq_j, with a convergence
    monitor that can stop a steady solve.

    At every execute() the pressure (kinematic p times rhoInf), the face
    centres Cf and the area vectors Sf of the given patches are gathered to
    the master, whose faces are mapped to material points of the shell
    (one snapfoam::shell::SurfaceProjector per run: the shape does not
    change during a steady solve) and summed into the generalised forces
    (snapfoam::shell::GeneralisedForceAccumulator) and the total pressure
    force. Sign: Sf points out of the fluid into the sheet on both sides of
    a baffle, so the force on the sheet is +rho sum(p Sf), the same as the
    pressure part of the built-in \c forces function object.

    Drag is the x component, lift z, side force y, all in N.

    Coupled (a solver that moves the shell and the mesh with it, such as
    apps/shellSimpleFoam): after setCoupled(true) the function object never
    ends the run itself (the solver decides, from the coupled residual and
    settled()), and faces are mapped again only when the solver says the
    shell moved (moveShell(q): the new state, a fresh projector, the window
    restarted: a window never mixes two shapes). The solver's record is
    written as "coupling" in result.json (setCouplingRecord).

    The surface model (largeRotation or shallow) and \c mirrorY are those
    of constant/shellProperties \c surface {} (read by
    Foam::shellCoupling::readSurfaceSettings, as shellSurface reads them),
    the one source of the shape that is meshed and of the shape the faces
    are mapped onto. The old controlDict entries \c surfaceModel and
    \c mirrorY are a FatalIOError saying so.

    With \c mirrorY only the half y >= 0 of a shell symmetric about the
    plane y = 0 is meshed (a symmetry plane). The values reported are then
    those of the whole shell: drag, lift and the generalised forces of the
    terms even in y are twice the half's, the side force and the
    generalised forces of terms odd in y are zero (the mirrored flow makes
    them cancel). The output says so.

    Convergence: over the last \c window iterations at the current shape
    both
    \verbatim
        drag    (max - min)/|mean|                              < tolerance
        forces  max_ij |(F_i - F_j) o s| / |mean(F) o s|          < tolerance
    \endverbatim
    with F_i the generalised forces of iteration i and s the coordinates'
    scale (snapfoam::shell::ShellEnergyModel::coordinateScale(), built
    once when the shell is read): the scaled diameter of the force vector
    relative to its scaled mean norm, the test of
    snapfoam::shell::ForceSettling, which the coupled solver
    apps/shellSimpleFoam applies too (one meaning of "settled" for a
    fixed-shape and a coupled solve). After at least \c minIterations
    iterations; or the initial residuals of p and U are both below
    \c residualFloor. With \c stopOnConvergence the final result is
    written and the run ends through Time::writeAndEnd(), which also
    writes the fields of the last iteration.

    Why the forces as one scaled vector, not each on its own (the test
    before): the state responds to a force through its scaled size (F o s
    is the energy-like load of the coupling iteration), and a force small
    in that norm moves the state by little however noisy it is relative
    to itself. With 36 Legendre coordinates the smallest forces still
    varied by 0.7% of themselves at the iteration cap while the drag was
    steady to 2e-5, and fixed-shape solves ended unconverged. A force zero
    by symmetry (mirrorY) is zero in the vector and adds nothing. With one
    coordinate the two tests are the same; the reported "variation" is the
    larger of the drag's and the forces' (both in result.json).

    Faces off the surface ("unmapped"): a face whose centre is farther than
    \c distanceTolerance from the surface or lands beyond the rim by more
    than \c planformTolerance. Such faces are INCLUDED in the generalised
    forces at their clamped material point, as they are in drag and lift:
    they are faces of the named sheet patches, so their pressure acts on the
    sheet (snappyHexMesh's baffle edges reach a fraction of a cell beyond
    the rim), excluding them would make F disagree with the total force
    (which must match OpenFOAM's \c forces), and their number is bounded
    by \c maxUnmappedFraction.
    Their count (union of the two tests), the fraction of the faces, and
    the fraction of the total pressure force they carry (|sum of their
    forces| / |total force|, and sum |f| / sum |f| over all faces) are in
    the log, shellForces.dat and result.json. More than
    \c maxUnmappedFraction of the faces unmapped is a FatalError at the
    first iteration (counts and tolerances named, result.json written with
    \c "writtenAt": "mappingFailure"): the patches do not match the shell
    state (a stale shape, a wrong patch, a mirrored case meshed whole).

    Output, in postProcessing/\<name\>/:
    - \<startTime\>/shellForces.dat : one line per \c writeInterval
      iterations (and the last one): iteration, drag, lift, side,
      F_j..., faces, outsidePlanform, farFromSurface, maxDistance,
      unmapped, unmappedForceFraction, variation over the window (the
      larger of the drag's and the scaled forces', above; -1 until the
      window is full), converged flag (0/1); the header has the
      coordinate scale
    - result.json : the final result, written when converged and at the
      end of the run (iteration cap): converged, stop reason, iterations,
      drag, lift, side, generalisedForces (names and values, in kinematics
      order), q, surfaceModel, mirrorY, mapping diagnostics (faces,
      outsidePlanform, farFromSurface, unmapped, unmappedFraction,
      maxUnmappedFraction, unmappedForce, unmappedForceFraction,
      unmappedAbsForceFraction, policy, distances and tolerances), the
      convergence test (settlingTest, coordinateScale, windowVariation
      and its parts dragVariation and forceVariation), final initial
      residuals of p and U, timings. A run that
      did not converge says \c "converged": false; at the iteration cap
      the fields of the last iteration are written as well. Written with
      nlohmann::json (a non-finite number is null), to result.json.tmp
      and renamed, so a reader never sees half a file.

Usage
    Example of function object specification:
    \verbatim
    libs    ("/abs/path/to/libsnapfoamFoamCoupling.so");

    functions
    {
        shellForces
        {
            type            shellForces;
            patches         (shell_top shell_bottom);
            rho             rhoInf;
            rhoInf          1.225;
            stateFile       "constant/shellState";
            shellProperties "constant/shellProperties";
            distanceTolerance 2.5e-3;
            maxUnmappedFraction 1e-3;
            window          30;
            tolerance       2e-3;
            minIterations   50;
            residualFloor   1e-5;
            stopOnConvergence yes;
            writeInterval   1;
        }
    }
    \endverbatim

    Where the entries comprise:
    \table
        Property     | Description                           | Required | Default
        type         | Type name: shellForces                | yes      |
        patches      | Patches of the sheet (both sides)     | yes      |
        rho          | Density: rhoInf (incompressible)      | no       | rhoInf
        rhoInf       | Free-stream density (kg/m^3)          | yes      |
        stateFile    | Dictionary with the state \c q (...)  | no | constant/shellState
        stateEntry   | Keyword of the state in stateFile     | no       | q
        shellProperties | Shell model dictionary             | no | constant/shellProperties
        distanceTolerance | A face farther from the surface is "far" (m) | yes |
        planformTolerance | A face beyond the rim by more is "outside" (m) | no | 1e-4
        maxUnmappedFraction | Largest fraction of faces far or outside, in [0, 1] | no | 1e-3
        window       | Iterations of the convergence window  | yes      |
        tolerance    | Drag's (max-min)/mean and the forces' scaled diameter/mean norm over the window | yes |
        minIterations | Iterations before convergence is tested | no  | window
        residualFloor | Converged when p and U initial residuals are below it (0: off) | no | 0
        stopOnConvergence | End the run when converged       | yes      |
        writeInterval | Iterations between lines of shellForces.dat | no | 1
        p            | Pressure field name                   | no       | p
        U            | Velocity field name (residual)        | no       | U
    \endtable

    The pressure is kinematic (p/rho) as in simpleFoam, and multiplied by
    rhoInf; a pressure field in Pa (compressible) is used as it is.

    Surface model and mirrorY come from the shellProperties file's
    \c surface {} sub-dictionary (model, mirrorY; see
    src/foamCoupling/shellModelDictionary/shellModelDictionary.H), e.g.
    \verbatim
    surface { model largeRotation; nx 80; ny 30; curvatureGrading 0.5;
              mirrorY yes; thickness 0; halfYOverlap 0.002; }
    \endverbatim

Note
    Numeric entries are read strictly (Foam::shellCoupling readers): a
    missing or invalid entry is a FatalIOError naming it. Every face of the
    patches is mapped; faces that land off the surface are counted
    (farFromSurface, outsidePlanform, unmapped), included, reported, and
    past maxUnmappedFraction stop the run: never dropped silently.

See also
    Foam::functionObjects::forces
    Foam::shellCoupling::readShellModel

SourceFiles
    shellForces.C

\*---------------------------------------------------------------------------*/

#ifndef snapfoam_functionObjects_shellForces_H
#define snapfoam_functionObjects_shellForces_H

#include "fvMeshFunctionObject.H"
#include "writeFile.H"
#include "wordRes.H"
#include "scalarList.H"
#include "labelList.H"
#include "Switch.H"
#include "OFstream.H"

#include "coupling/ForceSettling.hpp"
#include "surface/GeneralisedForces.hpp"

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace functionObjects
{

/*---------------------------------------------------------------------------*\
                        Class shellForces Declaration
\*---------------------------------------------------------------------------*/

class shellForces
:
    public fvMeshFunctionObject,
    public writeFile
{
public:

    //- One evaluation (whole-shell values when mirrorY)
    struct evaluation
    {
        label iteration = -1;
        vector force = Zero;
        scalarList generalised;
        label faces = 0;
        label outsidePlanform = 0;
        label farFromSurface = 0;
        //- Far or outside (a face may be both)
        label unmapped = 0;
        //- Force on the unmapped faces (whole shell when mirrorY)
        vector unmappedForce = Zero;
        //- |unmappedForce| / |force|
        scalar unmappedForceFraction = 0;
        //- sum |f| over unmapped faces / sum |f| over all faces
        scalar unmappedAbsForceFraction = 0;
        scalar maxDistance = 0;
        scalar rmsDistance = 0;
        //- max(dragVariation, forceVariation); -1 until the window is full
        scalar variation = -1;
        //- Drag's (max - min)/|mean| over the window (ForceSettling)
        scalar dragVariation = -1;
        //- Scaled diameter / scaled mean norm of F over the window
        scalar forceVariation = -1;
        scalar residualP = -1;
        scalar residualU = -1;
    };


private:

    // Private data

        // Read from dictionary

            //- Patches of the sheet
            wordRes patchNames_;

            //- Their indices
            labelList patchIDs_;

            word pName_;
            word UName_;
            word rhoName_;
            scalar rhoInf_;
            Switch mirrorY_;
            word surfaceModelName_;
            fileName stateFile_;
            word stateEntry_;
            fileName shellPropertiesFile_;
            scalar distanceTolerance_;
            scalar planformTolerance_;
            scalar maxUnmappedFraction_;
            label window_;
            scalar tolerance_;
            label minIterations_;
            scalar residualFloor_;
            Switch stopOnConvergence_;
            label writeInterval_;

        // The shell

            //- Names of the coordinates, in kinematics order
            wordList coordinateNames_;

            //- Whether each coordinate is odd in y (zero when mirrored)
            boolList oddInY_;

            //- The state used
            scalarList q_;

            //- Face-to-material mapping (master only; built once)
            std::unique_ptr<::snapfoam::shell::SurfaceProjector> projector_;

            //- Seconds to build the projector
            scalar projectorSeconds_;

            //- The surface (kinematics, planform, model), for moveShell
            std::unique_ptr<::snapfoam::shell::ShellSurface> surface_;

            //- The coordinates' scale (ShellEnergyModel::coordinateScale)
            scalarList coordinateScale_;

            //- Seconds to build it (the energy model; master only)
            scalar scaleSeconds_;

        // Coupling with a moving shell

            //- A solver moves the shell: no stop on convergence
            bool coupled_;

            //- The shell moved since the last mapping
            bool shellMoved_;

            //- The solver's record (JSON text), "coupling" in result.json
            std::string couplingRecord_;

        // State of the run

            //- Iterations executed in this run
            label executed_;

            //- The convergence test over the window (master only)
            std::unique_ptr<::snapfoam::shell::ForceSettling> settling_;

            //- The latest evaluation
            evaluation last_;

            //- Converged, and why ("window", "residuals") or ""
            bool converged_;
            word reason_;

            //- Final result written
            bool finalWritten_;

            //- Time spent mapping and summing (master), for the log
            scalar mappingSeconds_;

            //- Time of the last full mapping (every face projected twice:
            //- accumulator and cache)
            scalar fullMappingSeconds_;

        // Face mapping cache (master): the mesh is static in a steady
        // solve, so every face is mapped once and its dS/dq kept

            //- Faces mapped (-1: none yet)
            label cachedFaces_;

            //- dS/dq of each face: rows 3k..3k+2 for face k
            Eigen::MatrixXd virtualDisplacements_;

            //- Diagnostics of the mapping
            ::snapfoam::shell::ForceDiagnostics cachedDiagnostics_;

            //- Whether each cached face is unmapped (far or outside)
            std::vector<bool> unmappedFaces_;

            //- Times every face was mapped
            label mappings_;

            //- Cached sum checked once against the full accumulator
            bool cacheChecked_;
            scalar cacheDeviation_;


    // Private Member Functions

        //- Read the shell model, its surface settings and the state
        void readShell(const dictionary& dict);

        //- FatalError (every processor) when more than
        //- maxUnmappedFraction of the faces are unmapped
        void checkMapping(const evaluation& e);

        //- Gather, map and sum; the result on every processor
        evaluation evaluate();

        //- Initial residual of the named field, -1 if not solved
        scalar initialResidual(const word& fieldName) const;

        //- Header of shellForces.dat
        void writeFileHeader(Ostream& os) const;

        //- One line of shellForces.dat
        void writeLine(const evaluation& e);

        //- Write result.json (master) and a summary to Info; error, if
        //- not empty, is written as "error"
        void writeResult(const word& why, const std::string& error = "");

        //- No copy construct
        shellForces(const shellForces&) = delete;

        //- No copy assignment
        void operator=(const shellForces&) = delete;


public:

    //- Runtime type information
    TypeName("shellForces");


    // Constructors

        //- Construct from Time and dictionary
        shellForces
        (
            const word& name,
            const Time& runTime,
            const dictionary& dict
        );


    //- Destructor
    virtual ~shellForces();


    // Member Functions

        //- Read the dictionary (once per run; a changed dictionary is
        //- reported but the shell is not re-read)
        virtual bool read(const dictionary& dict);

        //- Gather, map, sum, log, test convergence (and end the run)
        virtual bool execute();

        //- Output is written by execute()
        virtual bool write();

        // Coupling with a moving shell (see Description)

            //- Hand the run's end to a coupled solver
            void setCoupled(bool coupled);

            //- The sheet's patches
            const labelList& patchIDs() const
            {
                return patchIDs_;
            }

            //- The shell (and the mesh with it) moved to state q
            void moveShell(const scalarList& q);

            //- The latest evaluation (forces on every processor)
            const evaluation& latest() const
            {
                return last_;
            }

            //- Forces settled at the current shape (window or residuals)
            bool settled() const
            {
                return converged_;
            }

            //- Iterations evaluated in this run
            label executed() const
            {
                return executed_;
            }

            //- A JSON object (as text) written as "coupling" in result.json
            void setCouplingRecord(const std::string& json);

            //- Write result.json now; why: "converged", "remesh", "capped"...
            void writeFinalResult(const word& why);

        //- At the end of the run (iteration cap): write the final result
        //- (converged false unless the criterion holds) and the fields
        //- of the last iteration
        virtual bool end();
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace functionObjects
} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
