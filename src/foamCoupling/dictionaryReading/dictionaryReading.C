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

#include "dictionaryReading.H"
#include "DynamicList.H"
#include "token.H"
#include "StringStream.H"
#include "Switch.H"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <string>

// * * * * * * * * * * * * * * * Local Functions * * * * * * * * * * * * * * //

namespace
{

using namespace Foam;

bool isPunctuation(const token& tok, const token::punctuationToken p)
{
    return tok.isPunctuation() && tok.pToken() == p;
}


// The value as written in the file: "3(1 2 3)", not ITstream's "3 ( 1 2 3 )"
std::string asWritten(const tokenList& tokens)
{
    OStringStream os;
    forAll(tokens, i)
    {
        const bool glued =
            i == 0
         || isPunctuation(tokens[i], token::BEGIN_LIST)
         || isPunctuation(tokens[i], token::BEGIN_BLOCK)
         || isPunctuation(tokens[i], token::END_LIST)
         || isPunctuation(tokens[i], token::END_BLOCK)
         || isPunctuation(tokens[i - 1], token::BEGIN_LIST)
         || isPunctuation(tokens[i - 1], token::BEGIN_BLOCK);

        if (!glued)
        {
            os << token::SPACE;
        }
        os << tokens[i];
    }
    return os.str();
}


// One keyword being read: finds its primitive entry and reports what is wrong
// with it, in the name of the public reader (caller) that was asked
class entryReader
{
    const char* caller_;
    const dictionary& dict_;
    const word& key_;
    const tokenList* tokensPtr_;

public:

    entryReader(const char* caller, const dictionary& dict, const word& key)
    :
        caller_(caller),
        dict_(dict),
        key_(key),
        tokensPtr_(nullptr)
    {
        // As dictionary::get: no recursion into parents, pattern keys match
        const entry* ePtr = dict.findEntry(key, keyType::REGEX);

        if (!ePtr)
        {
            FatalIOErrorIn(caller_, dict_)
                << "Missing entry '" << key_ << "' in dictionary "
                << dict_.name() << nl
                << exit(FatalIOError);
        }
        else if (ePtr->isDict())
        {
            FatalIOErrorIn(caller_, dict_)
                << "Entry '" << key_ << "' in dictionary " << dict_.name()
                << " is a sub-dictionary, expected a value" << nl
                << exit(FatalIOError);
        }
        else
        {
            tokensPtr_ = &ePtr->stream();
        }
    }

    const tokenList& tokens() const
    {
        return *tokensPtr_;
    }

    [[noreturn]] void fail(const std::string& problem) const
    {
        const tokenList& toks = tokens();

        OSstream& os = FatalIOErrorIn(caller_, dict_);
        os  << "Entry '" << key_ << "' in dictionary " << dict_.name();
        if (toks.size() && toks[0].lineNumber() > 0)
        {
            os  << " (line " << toks[0].lineNumber() << ')';
        }
        os  << ": value '" << asWritten(toks).c_str() << "' "
            << problem.c_str() << nl
            << exit(FatalIOError);

        // exit() ends the process or throws (FatalIOError.throwExceptions())
        std::abort();
    }

    // The value, which must be a single number
    const token& singleNumber() const
    {
        const tokenList& toks = tokens();

        if (toks.size() != 1)
        {
            fail(toks.empty() ? "is empty" : "is not a single number");
        }
        if (!toks[0].isNumber())
        {
            fail("is not a number");
        }
        return toks[0];
    }
};

} // End anonymous namespace


// * * * * * * * * * * * * * * * Global Functions  * * * * * * * * * * * * * //

Foam::scalar Foam::shellCoupling::readFiniteScalar
(
    const dictionary& dict,
    const word& key
)
{
    const entryReader reader(FUNCTION_NAME, dict, key);
    const scalar value = reader.singleNumber().number();

    if (!std::isfinite(value))
    {
        reader.fail("is not finite");
    }

    return value;
}


Foam::scalar Foam::shellCoupling::readPositiveScalar
(
    const dictionary& dict,
    const word& key
)
{
    const entryReader reader(FUNCTION_NAME, dict, key);
    const scalar value = reader.singleNumber().number();

    if (!std::isfinite(value))
    {
        reader.fail("is not finite");
    }
    if (!(value > 0))
    {
        reader.fail("is not positive (> 0)");
    }

    return value;
}


Foam::label Foam::shellCoupling::readPositiveLabel
(
    const dictionary& dict,
    const word& key
)
{
    const entryReader reader(FUNCTION_NAME, dict, key);
    const token& tok = reader.singleNumber();

    if (!tok.isLabel())
    {
        reader.fail("is not an integer");
    }

    const label value = tok.labelToken();

    if (value <= 0)
    {
        reader.fail("is not positive (> 0)");
    }

    return value;
}


Foam::scalarList Foam::shellCoupling::readScalarList
(
    const dictionary& dict,
    const word& key
)
{
    const entryReader reader(FUNCTION_NAME, dict, key);
    const tokenList& tokens = reader.tokens();
    const label nTokens = tokens.size();

    label i = 0;

    // Optional size prefix: N(...) or N{value}
    label declaredSize = -1;
    if (i < nTokens && tokens[i].isLabel())
    {
        declaredSize = tokens[i].labelToken();
        ++i;
        if (declaredSize < 0)
        {
            reader.fail("has a negative list size");
        }
    }

    DynamicList<scalar> values;

    if (i < nTokens && isPunctuation(tokens[i], token::BEGIN_LIST))
    {
        for (++i; i < nTokens && tokens[i].isNumber(); ++i)
        {
            values.append(tokens[i].number());
        }
        if (i == nTokens || !isPunctuation(tokens[i], token::END_LIST))
        {
            reader.fail("is not a list of numbers");
        }
        ++i;
    }
    else if
    (
        declaredSize >= 0
     && i + 2 < nTokens
     && isPunctuation(tokens[i], token::BEGIN_BLOCK)
     && tokens[i + 1].isNumber()
     && isPunctuation(tokens[i + 2], token::END_BLOCK)
    )
    {
        // Uniform list: N{value}
        values.resize(declaredSize, tokens[i + 1].number());
        i += 3;
    }
    else
    {
        reader.fail
        (
            "is not a list of numbers such as (1 2 3), 3(1 2 3) or 3{1}"
        );
    }

    if (i != nTokens)
    {
        reader.fail("has tokens after the list");
    }
    if (declaredSize >= 0 && declaredSize != values.size())
    {
        reader.fail
        (
            "declares " + std::to_string(declaredSize) + " values but has "
          + std::to_string(values.size())
        );
    }
    for (const scalar v : values)
    {
        if (!std::isfinite(v))
        {
            reader.fail("has a value that is not finite");
        }
    }

    return scalarList(std::move(values));
}


Foam::word Foam::shellCoupling::readWord
(
    const dictionary& dict,
    const word& key,
    const wordList& allowed
)
{
    const entryReader reader(FUNCTION_NAME, dict, key);
    const tokenList& toks = reader.tokens();

    if (toks.size() != 1)
    {
        reader.fail(toks.empty() ? "is empty" : "is not a single word");
    }
    if (!toks[0].isWord())
    {
        reader.fail("is not a word");
    }
    const word value = toks[0].wordToken();
    if (allowed.size() && !allowed.found(value))
    {
        std::string valid;
        forAll(allowed, i)
        {
            valid += (i ? ", " : "") + allowed[i];
        }
        reader.fail("is not one of " + valid);
    }
    return value;
}


bool Foam::shellCoupling::readSwitch
(
    const dictionary& dict,
    const word& key
)
{
    const entryReader reader(FUNCTION_NAME, dict, key);
    const tokenList& toks = reader.tokens();

    if (toks.size() != 1)
    {
        reader.fail(toks.empty() ? "is empty" : "is not a single word");
    }
    if (!toks[0].isWord())
    {
        reader.fail("is not a switch (yes | no)");
    }
    const Switch sw(toks[0].wordToken(), true);
    if (!sw.valid())
    {
        reader.fail("is not a switch (yes | no)");
    }
    return bool(sw);
}


void Foam::shellCoupling::rejectMovedEntry
(
    const dictionary& dict,
    const word& key,
    const std::string& movedTo
)
{
    const entry* ePtr = dict.findEntry(key, keyType::LITERAL);
    if (ePtr)
    {
        const std::string value =
            ePtr->isDict() ? std::string("{...}") : asWritten(ePtr->stream());
        FatalIOErrorInFunction(dict)
            << "Entry '" << key << "' (value '" << value.c_str() << "') in "
            << dict.name()
            << " is no longer read here: it moved to " << movedTo.c_str()
            << " (one source for every tool); remove it from "
            << dict.name() << nl << exit(FatalIOError);
    }
}


// * * * * * * * * * * * * * * * Command-line options  * * * * * * * * * * * //

namespace
{

// One number: the whole of text (surrounding blanks allowed), finite
bool parseNumber(const std::string& text, Foam::scalar& value)
{
    const char* begin = text.c_str();
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(begin, &end);
    if (end == begin || errno == ERANGE) return false;
    while (*end == ' ' || *end == '\t') ++end;
    if (*end != '\0' || !std::isfinite(v)) return false;
    value = v;
    return true;
}

[[noreturn]] void optionError(const Foam::word& name, const std::string& text, const std::string& what)
{
    FatalErrorInFunction
        << "Option -" << name << " '" << text.c_str() << "' " << what.c_str()
        << Foam::exit(Foam::FatalError);
    std::abort();
}

} // End anonymous namespace


Foam::scalar Foam::shellCoupling::readOptionScalar
(
    const argList& args,
    const word& name,
    const scalar limit
)
{
    const std::string text = args[name];
    scalar value = 0;
    if (!parseNumber(text, value))
    {
        optionError(name, text, "is not a finite number");
    }
    if (!(std::abs(value) <= limit))
    {
        optionError(name, text, "is out of range (magnitude at most " + std::to_string(limit) + ")");
    }
    return value;
}


Foam::label Foam::shellCoupling::readOptionLabel
(
    const argList& args,
    const word& name,
    const label minimum,
    const label maximum
)
{
    const std::string text = args[name];
    std::size_t used = 0;
    long long value = 0;
    try
    {
        value = std::stoll(text, &used);
    }
    catch (const std::exception&)
    {
        used = 0;
    }
    if (used == 0 || used != text.size() || value < minimum || value > maximum)
    {
        optionError
        (
            name, text,
            "is not an integer in [" + std::to_string(minimum) + ", " + std::to_string(maximum) + "]"
        );
    }
    return label(value);
}


Foam::scalarList Foam::shellCoupling::readOptionList
(
    const argList& args,
    const word& name,
    const scalar limit,
    const label maxSize
)
{
    const std::string text = args[name];
    const std::size_t open = text.find_first_not_of(" \t");
    const std::size_t close = text.find_last_not_of(" \t");
    if (open == std::string::npos || text[open] != '(' || text[close] != ')')
    {
        optionError(name, text, "is not a list '(a b ...)'");
    }
    DynamicList<scalar> values;
    std::istringstream is(text.substr(open + 1, close - open - 1));
    std::string item;
    while (is >> item)
    {
        scalar v = 0;
        if (!parseNumber(item, v))
        {
            optionError(name, text, "has '" + item + "', not a finite number");
        }
        if (!(std::abs(v) <= limit))
        {
            optionError(name, text, "has " + item + ", out of range (magnitude at most "
                        + std::to_string(limit) + ")");
        }
        if (values.size() >= maxSize)
        {
            optionError(name, text, "has more than " + std::to_string(maxSize) + " values");
        }
        values.append(v);
    }
    return scalarList(std::move(values));
}


// ************************************************************************* //
