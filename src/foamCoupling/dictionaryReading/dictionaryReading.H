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
    Strict readers for the numeric entries of snapfoam's input dictionaries.

    Unlike dictionary::get<scalar>, each reader insists on exactly the
    expected value and stops with a FatalIOError that names the keyword,
    the value as written and the dictionary file when the entry is missing,
    is a sub-dictionary, is not a number (or not a list of numbers), has
    trailing tokens, is not finite, or is out of range. Keywords are looked
    up like dictionary::get does (no recursion into parent dictionaries,
    pattern keys match).

    Lists may be written as (a b c), N(a b c) or N{a}. Words and switches
    are read just as strictly (readWord, readSwitch): one word token, or one
    of OpenFOAM's switch words (yes/no, true/false, on/off, ...).

SourceFiles
    dictionaryReading.C

\*---------------------------------------------------------------------------*/

#ifndef snapfoam_dictionaryReading_H
#define snapfoam_dictionaryReading_H

#include "argList.H"
#include "dictionary.H"
#include "scalarList.H"
#include "wordList.H"

#include <string>

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace shellCoupling
{

//- A finite scalar (a label is accepted as a scalar)
scalar readFiniteScalar(const dictionary& dict, const word& key);

//- A finite scalar > 0
scalar readPositiveScalar(const dictionary& dict, const word& key);

//- An integer > 0 (a value written with a decimal point or exponent is
//- rejected, not rounded)
label readPositiveLabel(const dictionary& dict, const word& key);

//- A list of finite scalars (possibly empty)
scalarList readScalarList(const dictionary& dict, const word& key);

//- A single word; with a non-empty `allowed`, one of them
word readWord
(
    const dictionary& dict,
    const word& key,
    const wordList& allowed = wordList()
);

//- A switch: yes/no, true/false, on/off, y/n, t/f, none (not a number)
bool readSwitch(const dictionary& dict, const word& key);

// Command-line options, read as strictly: the whole argument is the value
// (no trailing text), finite, within the bound; anything else is a
// FatalError naming the option and the argument as given. (argList's own
// get<scalar> takes 'nan' to a floating point exception under FOAM_SIGFPE
// and says "General error parsing" without the option's name.)

//- The scalar value of option -name, finite and |value| <= limit
scalar readOptionScalar(const argList& args, const word& name, scalar limit);

//- The integer value of option -name in [minimum, maximum]
label readOptionLabel(const argList& args, const word& name, label minimum, label maximum);

//- The list '(a b ...)' of option -name: finite values, |value| <= limit,
//- at most maxSize of them (an empty list is returned as such)
scalarList readOptionList(const argList& args, const word& name, scalar limit, label maxSize);

//- A literal entry that must not be there any more: FatalIOError naming
//- it, the dictionary and where it went (`movedTo`)
void rejectMovedEntry
(
    const dictionary& dict,
    const word& key,
    const std::string& movedTo
);


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace shellCoupling
} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
