// The bridge tokens the app was given, one per robot ("host:port"), in one JSON file written
// atomically (temp file, then replace), so a crash leaves the old file or the new one.
using System;
using System.Collections.Generic;
using System.IO;
using Newtonsoft.Json.Linq;

namespace HoloNav.Companion
{
    public class TokenStore
    {
        readonly string path;

        /// `path`: the file (the Unity glue passes Application.persistentDataPath + "/tokens.json").
        public TokenStore(string path) { this.path = path; }

        public string Get(string robot)
        {
            JObject all = Load();
            JToken t;
            return all.TryGetValue(robot, out t) && t.Type == JTokenType.String ? (string)t : null;
        }

        public void Put(string robot, string token)
        {
            JObject all = Load();
            all[robot] = token;
            Save(all);
        }

        public void Forget(string robot)
        {
            JObject all = Load();
            if (all.Remove(robot)) Save(all);
        }

        JObject Load()
        {
            try
            {
                if (!File.Exists(path)) return new JObject();
                JToken j = JToken.Parse(File.ReadAllText(path));
                return j as JObject ?? new JObject();
            }
            catch (Exception)
            {
                return new JObject();  // an unreadable file: pair again (never crash the app)
            }
        }

        void Save(JObject all)
        {
            string dir = Path.GetDirectoryName(Path.GetFullPath(path));
            if (!string.IsNullOrEmpty(dir)) Directory.CreateDirectory(dir);
            string tmp = path + ".tmp";
            File.WriteAllText(tmp, all.ToString());
            if (File.Exists(path)) File.Replace(tmp, path, null);
            else File.Move(tmp, path);
        }
    }
}
