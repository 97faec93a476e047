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
    dictionaryReadingTest

Description
    Test driver for Foam::shellCoupling::read* (dictionaryReading.H): reads one
    keyword of a dictionary file with the named reader and prints it, or
    fails the way the reader fails (FatalIOError, exit code 1).

Usage
    dictionaryReadingTest <file>
        <finiteScalar|positiveScalar|positiveLabel|scalarList|word|surfaceModelWord|switch>
        <key>

\*---------------------------------------------------------------------------*/

#include "argList.H"
#include "IFstream.H"
#include "dictionaryReading.H"

using namespace Foam;

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

int main(int argc, char *argv[])
{
    argList::addNote("Reads one keyword of a dictionary with a snapfoam reader");
    argList::noBanner();
    argList::noParallel();
    argList::noFunctionObjects();
    argList::addArgument("file");
    argList::addArgument("reader");
    argList::addArgument("key");

    argList args(argc, argv, false);

    const fileName file(args[1]);
    const word reader(args[2]);
    const word key(args[3]);

    IFstream is(file);
    if (!is.good())
    {
        FatalErrorInFunction
            << "Cannot read " << file << exit(FatalError);
    }
    const dictionary dict(is);

    Info<< key << " = ";
    if (reader == "finiteScalar")
    {
        Info<< shellCoupling::readFiniteScalar(dict, key) << endl;
    }
    else if (reader == "positiveScalar")
    {
        Info<< shellCoupling::readPositiveScalar(dict, key) << endl;
    }
    else if (reader == "positiveLabel")
    {
        Info<< shellCoupling::readPositiveLabel(dict, key) << endl;
    }
    else if (reader == "scalarList")
    {
        Info<< shellCoupling::readScalarList(dict, key) << endl;
    }
    else if (reader == "word")
    {
        Info<< shellCoupling::readWord(dict, key) << endl;
    }
    else if (reader == "surfaceModelWord")
    {
        Info<< shellCoupling::readWord
            (
                dict, key, wordList({"largeRotation", "shallow"})
            ) << endl;
    }
    else if (reader == "switch")
    {
        Info<< (shellCoupling::readSwitch(dict, key) ? "true" : "false")
            << endl;
    }
    else
    {
        FatalErrorInFunction
            << "Unknown reader " << reader << exit(FatalError);
    }

    return 0;
}


// ************************************************************************* //
