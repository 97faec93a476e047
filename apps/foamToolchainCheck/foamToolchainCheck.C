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
    foamToolchainCheck

Group
    snapfoam utilities

Description
    Proves that the CMake build against Debian's OpenFOAM works: creates the
    Time of a case, reads constant/shellProperties (if present) as an
    IOdictionary and lists its keywords.

Usage
    foamToolchainCheck [-case dir]

\*---------------------------------------------------------------------------*/

#include "argList.H"
#include "Time.H"
#include "IOdictionary.H"

using namespace Foam;

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

int main(int argc, char *argv[])
{
    argList::addNote
    (
        "Checks snapfoam's OpenFOAM toolchain: reads constant/shellProperties"
        " and lists its keywords"
    );
    argList::noParallel();

    #include "setRootCase.H"
    #include "createTime.H"

    IOobject shellPropertiesIO
    (
        "shellProperties",
        runTime.constant(),
        runTime,
        IOobject::READ_IF_PRESENT,
        IOobject::NO_WRITE
    );

    if (shellPropertiesIO.typeHeaderOk<IOdictionary>(true))
    {
        const IOdictionary shellProperties(shellPropertiesIO);

        Info<< "shellProperties: " << shellProperties.size() << " entries" << nl;
        for (const word& key : shellProperties.toc())
        {
            Info<< "    " << key << nl;
        }
    }
    else
    {
        Info<< "shellProperties: not present in "
            << runTime.path()/runTime.constant() << nl;
    }

    Info<< nl << "End" << nl << endl;

    return 0;
}


// ************************************************************************* //
