// yaml_checks.h: what every sinew YAML reader (the model, model_yaml.cpp, and the trial manifest,
// capture/trial.cpp) checks beyond yaml-cpp. yaml-cpp keeps a key given twice and answers a
// lookup with the first, accepts a sequence or mapping as a key ("? [a, b] : c"), passes bytes
// that are not UTF-8 through, and a lookup of a misspelt key ("dampng") just finds nothing. Each
// of these is refused here naming file and line, before any value is used.
#pragma once

#include <yaml-cpp/yaml.h>

#include <initializer_list>
#include <string>

namespace sinew {

/** Every mapping of the document, at any depth: keys are scalars, none appears twice; every
 * scalar is UTF-8. InputError "FILE:LINE: ..." otherwise. */
void validateYamlDocument(const YAML::Node& root, const std::string& file);

/** InputError "FILE:LINE: WHAT: unknown key 'k' (known: ...; nearest ...)" when the mapping has
 * a key outside `known`. Does nothing for a node that is not a mapping. */
void requireKnownKeys(const YAML::Node& map, std::initializer_list<const char*> known,
                      const std::string& file, const std::string& what);

}  // namespace sinew
