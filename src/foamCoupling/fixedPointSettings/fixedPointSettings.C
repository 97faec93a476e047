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

\*---------------------------------------------------------------------------*/

#include "fixedPointSettings.H"

#include "dictionaryReading.H"
#include "error.H"

#include "core/Error.hpp"

// * * * * * * * * * * * * * * * Local Functions * * * * * * * * * * * * * * //

namespace
{

using namespace Foam;

// scripts/snapfoamloop/config.py's bounds
constexpr scalar maxFixedPointTolerance = 10;   // config.py: fixedPointTolerance maximum=10.0
constexpr label maxLoadIncrements = 10000;      // config.py: MAX_LOAD_INCREMENTS (the shell
                                                // step's continuation cap fails beyond)

// FatalIOError naming the entry when value > maximum
template<class Type>
void requireAtMost(const dictionary& dict, const word& key, const Type value, const Type maximum)
{
    if (value > maximum)
    {
        FatalIOErrorInFunction(dict)
            << "Entry '" << key << "' in dictionary " << dict.name() << ": value " << value
            << " is above its maximum " << maximum << nl << exit(FatalIOError);
    }
}

} // End anonymous namespace


// * * * * * * * * * * * * * * * Global Functions  * * * * * * * * * * * * * //

Foam::shellCoupling::fixedPointSettings
Foam::shellCoupling::readFixedPointSettings(const dictionary& dict)
{
    namespace sh = ::snapfoam::shell;
    fixedPointSettings s;
    s.accelerator = readWord(dict, "accelerator", wordList({"constant", "aitken", "IQN-ILS"}));
    s.acceleratorOptions.initialRelaxation = readPositiveScalar(dict, "initialRelaxation");
    s.acceleratorOptions.maxColumns = int(readPositiveLabel(dict, "maxColumns"));
    s.options.tolerance = readPositiveScalar(dict, "fixedPointTolerance");
    requireAtMost(dict, "fixedPointTolerance", s.options.tolerance, maxFixedPointTolerance);
    const label loadIncrements = readPositiveLabel(dict, "loadIncrements");
    requireAtMost(dict, "loadIncrements", loadIncrements, maxLoadIncrements);
    s.options.step.loadIncrements = int(loadIncrements);
    s.minimiser = readWord(dict, "minimiser", wordList({"newton", "lbfgs"}));
    if (s.minimiser == "lbfgs") s.options.step.minimiser = sh::Minimiser::NloptLbfgs;
    try
    {
        s.acceleratorOptions.validate();
        s.options.validate();
    }
    catch (const sh::InputError& e)
    {
        FatalIOErrorInFunction(dict) << e.what() << nl << exit(FatalIOError);
    }
    return s;
}


// ************************************************************************* //
