#pragma once
// Which files a glTF scene's buffer and image URIs may make the loader read.
// vplpool renders scenes from collections it did not make, so a URI must not
// reach files the scene's author has no business with (../../etc/passwd, an
// absolute path, a symbolic link leading out): a relative URI is resolved
// against the scene's folder, percent-decoded as tinygltf decodes it, with
// symbolic links followed, and must land in that folder or below, or in one of
// the extra folders the user allowed. Absolute paths and URI schemes other
// than data: (embedded bytes, checked by the loader) are refused.
#include <string>
#include <vector>

namespace vpl {

struct UriPolicy {
    // Folders besides the scene's own (with their subfolders) that URIs may lead
    // into: `--allow-folder DIR` on render, reference and inspect.
    std::vector<std::string> allowedFolders;
};

// The percent-decoding tinygltf applies to URIs before it opens them ("%20"
// and "+" become spaces), so that what is checked is what is read.
std::string decodeUri(const std::string& uri);

struct ResolvedUri {
    std::string path;       // the file as the loader opens it: the scene's folder joined with the decoded URI
    std::string canonical;  // absolute, symbolic links resolved (for the list of files the scene read)
    std::string error;      // non-empty when refused: what was wrong, naming only the URI and the scene's folder
};

// Resolves a buffer or image URI (not a data: URI) of a scene whose folder is
// `sceneFolder` ("" = the current folder). A refusal's message names the URI
// and the folders it may reach, never anything about what lies outside (no
// bytes, no size, not even whether it exists).
ResolvedUri resolveSceneUri(const std::string& uri, const std::string& sceneFolder, const UriPolicy& policy);

}  // namespace vpl
