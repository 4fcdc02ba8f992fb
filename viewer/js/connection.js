// The WebSocket to the engine (docs/serve.md): JSON text messages both ways, pictures as binary
// messages (4-byte little-endian header length, the JSON header, the encoded image). Reconnects
// after a lost connection.

export class Connection {
  constructor(token, handlers) {
    this.token = token;
    this.handlers = handlers;  // {message(obj), frame(header, bytes: Uint8Array), open(), close()}
    this.ws = null;
    this.retry = 500;
    this.connect();
  }
  connect() {
    const proto = location.protocol === 'https:' ? 'wss:' : 'ws:';
    // Without a token in the page's URL the engine's cookie (set by the first page load) lets us in.
    const query = this.token ? `?token=${encodeURIComponent(this.token)}` : '';
    const ws = new WebSocket(`${proto}//${location.host}/ws${query}`);
    ws.binaryType = 'arraybuffer';
    ws.onopen = () => { this.retry = 500; this.handlers.open?.(); };
    ws.onmessage = (ev) => {
      if (typeof ev.data === 'string') {
        let m;
        try { m = JSON.parse(ev.data); } catch { return; }
        this.handlers.message(m);
      } else {
        const buf = ev.data, len = new DataView(buf).getUint32(0, true);
        const header = JSON.parse(new TextDecoder().decode(new Uint8Array(buf, 4, len)));
        this.handlers.frame(header, new Uint8Array(buf, 4 + len));
      }
    };
    ws.onclose = () => {
      this.handlers.close?.();
      setTimeout(() => this.connect(), this.retry);
      this.retry = Math.min(5000, this.retry * 2);
    };
    this.ws = ws;
  }
  get open() { return this.ws && this.ws.readyState === WebSocket.OPEN; }
  send(obj) {
    if (!this.open) return false;
    this.ws.send(JSON.stringify(obj));
    return true;
  }
}
