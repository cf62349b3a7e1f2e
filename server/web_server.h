// web_server.h: a local HTTP server for static files with one WebSocket endpoint, on civetweb.
// Files come from a document root; the WebSocket at /ws carries text messages both ways. Each
// connected client has a numeric id; callbacks run on civetweb's worker threads, so the handler
// must be thread-safe. send() and broadcastFrame() may be called from any thread, also while a
// client disconnects (a closed client is dropped under the same lock that guards writing to it).
// Frames are flow-controlled: broadcastFrame() skips a client that has kFrameWindow frames it has
// not acknowledged yet, so a slow browser (software WebGL, a busy machine) always gets the newest
// frame instead of a growing backlog of old ones.
// Not here: what the messages mean (server/session.h).
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>

struct mg_context;
struct mg_connection;

namespace sinew {

struct WebServerOptions {
  std::string host = "127.0.0.1";
  int port = 8080;           ///< 0: any free port (see WebServer::port)
  std::string documentRoot;  ///< folder served at /
};

struct WebSocketHandler {
  /** Returns the first message for a new client (or ""), sent before any broadcast reaches it. */
  std::function<std::string(int client)> onOpen;
  std::function<void(int client, const std::string& text)> onMessage;
  std::function<void(int client)> onClose;
};

class WebServer {
 public:
  /** Starts listening; InputError naming host and port when it cannot (e.g. the port is in use),
   * or the document root when it is not a folder. */
  WebServer(const WebServerOptions& options, WebSocketHandler handler);
  ~WebServer();
  WebServer(const WebServer&) = delete;
  WebServer& operator=(const WebServer&) = delete;

  /** The port actually bound. */
  int port() const { return m_port; }
  /** "http://HOST:PORT/" */
  std::string address() const;
  /** Sends a text message to one client; false when it is gone. */
  bool send(int client, const std::string& text);
  /** Sends a frame to every client with fewer than kFrameWindow frames unacknowledged. */
  void broadcastFrame(const std::string& text);
  /** A client has drawn one of its frames. */
  void acknowledge(int client);
  static constexpr int kFrameWindow = 2;
  int numClients() const;

 private:
  static int onConnect(const mg_connection* conn, void* self);
  static void onReady(mg_connection* conn, void* self);
  static int onData(mg_connection* conn, int bits, char* data, size_t len, void* self);
  static void onCloseConn(const mg_connection* conn, void* self);
  bool write(mg_connection* conn, const std::string& text);

  WebServerOptions m_options;
  WebSocketHandler m_handler;
  mg_context* m_ctx = nullptr;
  int m_port = 0;
  mutable std::mutex m_mutex;  // guards m_clients and writes to them
  struct Client {
    mg_connection* conn = nullptr;
    int unacknowledged = 0;
  };
  std::map<int, Client> m_clients;  // ready clients by id
  int m_nextId = 1;
};

}  // namespace sinew
