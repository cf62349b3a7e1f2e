// model_yaml.h: reads the sinew YAML model format (model/FORMAT.md) into a ModelDescription.
// Errors are InputError naming the file, the line and the problem. Angles in the file are degrees.
#pragma once

#include "model/model.h"

#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

namespace sinew {

/** Parses YAML text; `file` names it in messages. */
ModelDescription parseModelYaml(const std::string& text, const std::string& file);
/** Reads and parses a model file. */
ModelDescription readModelYaml(const std::string& path);

/** Directory of the built-in models (model/data). */
std::string builtinModelDir();
/** A built-in model name (e.g. "arm2") or a path to a .yaml or .osim file, resolved to a path. */
std::string resolveModelPath(const std::string& nameOrPath);
/** Prints an import's warnings, one line each, but at most 3 of one kind (same text up to the
 * location and the quoted names) followed by "... and N more like that": a model with a million
 * unknown elements gives a few lines, not a million. */
void printImportWarnings(const std::vector<std::string>& warnings, std::ostream& out);
/** Loads a model by built-in name or path and builds it (warnings via printImportWarnings). */
std::unique_ptr<Model> loadModel(const std::string& nameOrPath);

}  // namespace sinew
