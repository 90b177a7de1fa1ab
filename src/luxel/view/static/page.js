// The `luxel view` page: the viewer of viewer.js on a WebSocket to the server that served
// this page. The run's token comes from this page's URL and goes with the socket.
import { mount, websocketTransport } from "./viewer.js";

const token = new URLSearchParams(location.search).get("token") || "";
const scheme = location.protocol === "https:" ? "wss:" : "ws:";
const url = `${scheme}//${location.host}/ws?token=${encodeURIComponent(token)}`;
window.luxelViewer = mount(document.getElementById("app"), websocketTransport(url),
                           { ids: true, keyTarget: document });
