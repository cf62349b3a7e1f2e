// output_file.h: every file sinew writes goes through OutputFile. The bytes go to a temporary
// file in the destination's folder (so the final rename stays on one file system and is atomic)
// and the file appears under its name only when commit() has flushed, closed and checked every
// write: a full disk, a file-size limit or an I/O error is an InputError naming the file and the
// system's reason, and a reader never sees a truncated file. Without commit() (an exception, a
// crash) the temporary is removed and an older file of that name, if any, stays as it was.
// Not here: what is written (the .sto/.trc/.csv writers and the JSON summaries use this).
#pragma once

#include <memory>
#include <ostream>
#include <string>

namespace sinew {

class OutputFile {
 public:
  /** Opens a temporary next to path; InputError naming path when the folder is not writable. */
  explicit OutputFile(std::string path);
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  /** The stream to write to; seekp/tellp work (the .sto streams rewrite their header). */
  std::ostream& stream() { return m_stream; }
  const std::string& path() const { return m_path; }
  /** Pushes what is buffered to the system; InputError naming the file on a failed write. */
  void flush();
  /** Flushes, closes and renames the temporary to path; InputError naming the file and the
   * system's reason (e.g. "No space left on device") when any write, the close or the rename
   * failed. */
  void commit();

 private:
  class Buffer;
  [[noreturn]] void fail(int error);
  std::string m_path, m_temporary;
  std::unique_ptr<Buffer> m_buffer;
  std::ostream m_stream;
  bool m_committed = false;
};

/** Writes text to path through an OutputFile (the JSON summaries). */
void writeTextFile(const std::string& path, const std::string& text);

}  // namespace sinew
