// widget.js - the anywidget front end (thesis_lib/classroom/webwidget.py): the same live prototype in a
// notebook cell. Python -> JS: {type:'send', text}, {type:'attitude', att}, {type:'fault', name, on},
// {type:'gyrocompass', hz, noise, bias};
// JS -> Python: {type:'line', line} for every line the firmware prints.
import { mount } from './ui.js';

export default {
  render({ model, el }) {
    const h = mount(el, { seed: model.get('seed'), timing: model.get('timing'), sensors: model.get('sensors') });
    h.onLine((line) => model.send({ type: 'line', line }));
    const onMsg = (msg) => {
      if (!msg || typeof msg !== 'object') return;
      if (msg.type === 'send') h.send(String(msg.text));
      else h.worker.postMessage(msg);
    };
    model.on('msg:custom', onMsg);
    return () => { model.off('msg:custom', onMsg); h.destroy(); };
  },
};
